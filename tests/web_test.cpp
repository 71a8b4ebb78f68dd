// The pages people look at, opened in headless Chromium (Debian's chromium) with every network
// request refused: emovae view's animated skeletons are drawn and move; emovae survey's page,
// answered by a scripted participant clicking its buttons, gives answers that survey-results
// tabulates.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <tuple>

#define STB_IMAGE_IMPLEMENTATION
#include "stb_image.h"

#include "host/eval/survey.h"
#include "host/motion/bvh.h"
#include "host/render/contact_sheet.h"
#include "host/render/report_page.h"

namespace emovae {
namespace {
namespace fs = std::filesystem;

const std::string kEmovae = EMOVAE_BINARY;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

int run(const std::string& command) { return std::system((command + " >/dev/null 2>&1").c_str()); }

bool have_chromium() { return run("command -v chromium") == 0; }

// Headless Chromium, as root, with no GPU, and every host name unresolvable: nothing loads
// from the network.
std::string chromium(const std::string& arguments) {
  return "timeout 120 chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run "
         "--host-resolver-rules='MAP * ~NOTFOUND' " + arguments;
}

// A clip of a body of hips, two legs and two arms swinging at a walking pace. With a reference
// root (as the data set has: joint_Root, still at the origin), the hips travel 1.5 m/s along X.
motion::Motion swinging_clip(size_t frames, bool reference_root = false) {
  motion::Motion m;
  const int hips = reference_root ? 1 : 0;
  auto joint = [&](const std::string& name, int parent, glm::dvec3 offset, bool end) {
    motion::Joint j;
    j.name = name;
    j.parent = parent;
    j.offset = offset;
    j.channels = {motion::Channel::Zrotation, motion::Channel::Xrotation, motion::Channel::Yrotation};
    if (parent < 0) j.channels.insert(j.channels.begin(), {motion::Channel::Xposition, motion::Channel::Yposition, motion::Channel::Zposition});
    j.first_channel = m.skeleton.channel_count();
    j.has_end_site = end;
    j.end_site = {0, -40, 0};
    m.skeleton.joints.push_back(j);
  };
  if (reference_root) joint("joint_Root", -1, {0, 0, 0}, false);
  joint("Hips", hips - 1, {0, 90, 0}, false);
  if (reference_root) m.skeleton.joints.back().channels.insert(m.skeleton.joints.back().channels.begin(),
                                                              {motion::Channel::Xposition, motion::Channel::Yposition,
                                                               motion::Channel::Zposition});
  joint("UpperLeg_L", hips, {10, 0, 0}, true);
  joint("UpperLeg_R", hips, {-10, 0, 0}, true);
  joint("Chest", hips, {0, 30, 0}, false);
  joint("UpperArm_L", hips + 3, {18, 20, 0}, true);
  joint("UpperArm_R", hips + 3, {-18, 20, 0}, true);
  m.frame_count = frames;
  for (size_t f = 0; f < frames; ++f) {
    const double swing = 35 * std::sin(2 * M_PI * double(f) / 30.0);
    if (reference_root) m.values.insert(m.values.end(), {0, 0, 0, 0, 0, 0});
    m.values.insert(m.values.end(), {reference_root ? 5.0 * double(f) : 0.0, 90, 2.0 * double(f), 0, 0, 0});
    for (double angle : {swing, -swing, 0.0, -swing, swing}) m.values.insert(m.values.end(), {0, angle, 0});
  }
  return m;
}

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;
  const unsigned char* at(int x, int y) const { return &rgb[(size_t(y) * w + x) * 3]; }
};

Image load_png(const fs::path& p) {
  Image img;
  int channels = 0;
  unsigned char* data = stbi_load(p.c_str(), &img.w, &img.h, &channels, 3);
  if (!data) return img;
  img.rgb.assign(data, data + size_t(img.w) * img.h * 3);
  stbi_image_free(data);
  return img;
}

// Pixels of the skeletons: dark or strongly coloured, in the canvas area.
bool skeleton_pixel(const unsigned char* p) {
  const int lo = std::min({p[0], p[1], p[2]}), hi = std::max({p[0], p[1], p[2]});
  return hi < 90 || hi - lo > 90;
}

class WebTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_chromium()) GTEST_SKIP() << "chromium is not installed (apt-get install chromium): skipped";
    dir_ = fs::temp_directory_path() / ("emovae_web_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(WebTest, ViewPageIsSelfContainedAndItsSkeletonsMove) {
  motion::write_bvh(swinging_clip(90), dir_ / "a.bvh");
  motion::write_bvh(swinging_clip(60), dir_ / "b.bvh");
  ASSERT_EQ(run(kEmovae + " view --bvh " + (dir_ / "a.bvh").string() + " --bvh " + (dir_ / "b.bvh").string() + " --out " +
                (dir_ / "view.html").string() + " --size 300"),
            0);
  const std::string page = read_text(dir_ / "view.html");
  for (const char* outside : {"http:", "https:", "<link", "src=", "url(", "@import"})
    EXPECT_EQ(page.find(outside), std::string::npos) << "the page refers to something outside it: " << outside;
  // Two times a quarter of a swing apart, paused there (#t=): the skeletons are drawn at both,
  // and differ between them.
  std::vector<Image> shots;
  for (const char* t : {"0.25", "0.5"}) {
    const fs::path png = dir_ / (std::string("t") + t + ".png");
    ASSERT_EQ(run(chromium("--window-size=800,480 --screenshot=" + png.string() + " 'file://" + (dir_ / "view.html").string() +
                           "#t=" + t + "'")),
              0);
    shots.push_back(load_png(png));
    ASSERT_GT(shots.back().w, 0) << "no screenshot";
  }
  // The canvases: 300 x 300 each from (17, 48) and (331, 48) in this layout.
  for (int canvas = 0; canvas < 2; ++canvas) {
    size_t drawn[2] = {0, 0}, differ = 0;
    for (int y = 50; y < 345; ++y)
      for (int x = 19 + 314 * canvas; x < 315 + 314 * canvas; ++x) {
        for (int s = 0; s < 2; ++s) drawn[s] += skeleton_pixel(shots[s].at(x, y));
        differ += std::memcmp(shots[0].at(x, y), shots[1].at(x, y), 3) != 0;
      }
    EXPECT_GT(drawn[0], 300u) << "canvas " << canvas << ": no skeleton drawn";
    EXPECT_GT(drawn[1], 300u) << "canvas " << canvas << ": no skeleton drawn";
    EXPECT_GT(differ, 200u) << "canvas " << canvas << ": the skeleton did not move";
  }
}

// A participant script, added to a copy of the page: on load it clicks start, then for trial k
// the k % 5-th emotion and "yes" on even trials, then next; at the end it copies the answers
// the page wrote into the DOM, where --dump-dom shows them.
const char* kParticipant = R"(<script>
window.addEventListener("load", () => {
  document.getElementById("participant").value = "scripted";
  document.getElementById("start").click();
  let k = 0;
  const step = () => {
    if (!document.getElementById("done").hidden) {
      const pre = document.createElement("pre");
      pre.id = "captured";
      pre.textContent = document.getElementById("answers").value;
      document.body.appendChild(pre);
      return;
    }
    document.querySelectorAll('input[name="emotion"]')[k % 5].click();
    document.querySelectorAll('input[name="still"]')[k % 2].click();
    document.getElementById("next").click();
    ++k;
    setTimeout(step, 50);
  };
  setTimeout(step, 50);
});
</script>
</body>)";

TEST_F(WebTest, SurveyRoundTripsThroughAScriptedParticipant) {
  fs::create_directories(dir_ / "generated");
  std::ofstream index(dir_ / "generated" / "index.csv");
  index << "content,style,emotion,alpha,frames,file\n";
  const char* emotions[] = {"angry", "happy", "sad", "tired"};
  for (int i = 0; i < 8; ++i) {
    const std::string file = "g" + std::to_string(i) + ".bvh";
    motion::write_bvh(swinging_clip(40 + i), dir_ / "generated" / file);
    index << "x/dataset-1_walk_normal_001.bvh,y/dataset-1_run_" << emotions[i % 4] << "_001.bvh," << emotions[i % 4]
          << ",0.3,40," << file << "\n";
  }
  index.close();
  auto make = [&](const std::string& name, int seed) {
    return run(kEmovae + " survey --from " + (dir_ / "generated").string() + " --out " + (dir_ / name).string() +
               " --clips 6 --controls 0 --seed " + std::to_string(seed));
  };
  ASSERT_EQ(make("survey", 3), 0);
  ASSERT_EQ(make("again", 3), 0);
  ASSERT_EQ(make("other", 4), 0);
  const std::string manifest = read_text(dir_ / "survey" / "manifest.csv");
  EXPECT_EQ(manifest, read_text(dir_ / "again" / "manifest.csv"));  // seeded: the same order
  EXPECT_NE(manifest, read_text(dir_ / "other" / "manifest.csv"));
  const std::string page = read_text(dir_ / "survey" / "index.html");
  for (const char* outside : {"http:", "https:", "src=", "url("}) EXPECT_EQ(page.find(outside), std::string::npos) << outside;
  EXPECT_EQ(page.find("walk_normal"), std::string::npos) << "the page tells participants where a clip came from";

  std::string scripted = page;
  scripted.replace(scripted.rfind("</body>"), 7, kParticipant);
  std::ofstream(dir_ / "survey" / "scripted.html") << scripted;
  const fs::path dom = dir_ / "dom.html";
  ASSERT_EQ(std::system((chromium("--virtual-time-budget=20000 --dump-dom 'file://" + (dir_ / "survey" / "scripted.html").string() +
                                  "' > " + dom.string() + " 2>/dev/null"))
                            .c_str()),
            0);
  const std::string html = read_text(dom);
  const auto begin = html.find("<pre id=\"captured\">"), end = html.find("</pre>", begin);
  ASSERT_NE(begin, std::string::npos) << "the scripted participant did not finish";
  std::string answers = html.substr(begin + 19, end - begin - 19);
  std::ofstream(dir_ / "answers.csv") << answers;
  std::istringstream lines(answers);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "participant,trial,clip,answer_emotion,still_content,seconds");
  int rows = 0;
  while (std::getline(lines, line)) {
    EXPECT_EQ(line.rfind("scripted," + std::to_string(rows + 1) + ",c00" + std::to_string(rows + 1) + ",", 0), 0u) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 6);

  const auto styles = eval::read_survey_styles(dir_ / "survey");
  EXPECT_EQ(styles, data::paper_styles());  // as the survey wrote them
  const auto clips = eval::read_manifest(dir_ / "survey", styles);
  const auto read = eval::read_answers({dir_ / "answers.csv"}, styles);
  ASSERT_EQ(read.size(), 6u);
  const std::string table = eval::tabulate_survey(clips, read, styles, nullptr, {});
  EXPECT_NE(table.find("6 answers from 1 participant(s)"), std::string::npos) << table;
  // And through the command: the same table.
  ASSERT_EQ(std::system((kEmovae + " survey-results --survey " + (dir_ / "survey").string() + " " + (dir_ / "answers.csv").string() +
                         " --out " + (dir_ / "results.md").string() + " >/dev/null 2>&1").c_str()),
            0);
  EXPECT_NE(read_text(dir_ / "results.md").find("| generated |"), std::string::npos);
}

// Skeleton pixels of a rectangle of an image: their count and bounding box.
struct Drawn {
  size_t count = 0;
  int left = 1 << 30, right = -1, top = 1 << 30, bottom = -1;
};
Drawn drawn_in(const Image& img, int x0, int y0, int w, int h) {
  Drawn d;
  for (int y = y0; y < y0 + h && y < img.h; ++y)
    for (int x = x0; x < x0 + w && x < img.w; ++x)
      if (skeleton_pixel(img.at(x, y))) {
        ++d.count;
        d.left = std::min(d.left, x), d.right = std::max(d.right, x);
        d.top = std::min(d.top, y), d.bottom = std::max(d.bottom, y);
      }
  return d;
}

// The same clip with its left arm's X rotation changed by `degrees`.
motion::Motion with_left_arm_turned(const motion::Motion& m, double degrees) {
  motion::Motion out = m;
  for (const auto& j : m.skeleton.joints)
    if (j.name == "UpperArm_L")
      for (size_t f = 0; f < m.frame_count; ++f) out.frame(f)[j.first_channel + 1] += degrees;
  return out;
}

TEST(ContactSheetTest, PartChangesNameTheBodyPartThatChangedAndWrapAngles) {
  const motion::Motion a = swinging_clip(30, true), b = with_left_arm_turned(a, 30);
  const render::PartChanges same = render::part_changes(a, a);
  const render::PartChanges changed = render::part_changes(a, b);
  ASSERT_EQ(changed.parts, (std::vector<std::string>{"torso", "left arm", "right arm", "left leg", "right leg"}));
  for (size_t p = 0; p < changed.parts.size(); ++p)
    for (size_t f = 0; f < 30; ++f) {
      EXPECT_EQ(same.degrees[p][f], 0.0);
      // The arm's three rotation channels: one changed by 30 degrees, a mean of 10.
      EXPECT_NEAR(changed.degrees[p][f], changed.parts[p] == "left arm" ? 10.0 : 0.0, 1e-9) << changed.parts[p];
    }
  // 179 and -179 degrees are 2 apart, not 358.
  motion::Motion c = a, d = a;
  const size_t column = a.skeleton.joints[5].first_channel;  // UpperArm_L's first rotation
  c.frame(0)[column] = 179, d.frame(0)[column] = -179;
  EXPECT_NEAR(render::part_changes(c, d).degrees[1][0], 2.0 / 3.0, 1e-9);
}

// A body whose hips travel 3 m from a reference root that stays at the origin: drawn at t = 2 s,
// the skeleton fills its panel (the sheet is cropped to the body) and no bone runs from the
// hips towards the root (the stray line of earlier sheets).
TEST_F(WebTest, SheetsAreCroppedToTheBodyWithoutTheReferenceRoot) {
  const motion::Motion content = swinging_clip(90, true), generated = with_left_arm_turned(content, 40);
  const render::SheetOptions o{5, 0.5, 0.0, 150};  // panels 150 x 200; the fifth at t = 2 s
  render::render_contact_sheet({{"content", &content}}, o, dir_ / "rows.png");
  render::render_change_sheet({"content", &content}, {"generated", &generated}, o, dir_ / "change.png");
  const Image rows = load_png(dir_ / "rows.png"), change = load_png(dir_ / "change.png");
  ASSERT_GT(rows.w, 0);
  ASSERT_GT(change.w, 0);
  // Each sheet's fifth time, both views (panel tops: 27 on the rows sheet, 44 on the change sheet).
  for (auto [img, top, name] : {std::tuple{&rows, 27, "rows"}, {&change, 44, "change"}})
    for (int view = 0; view < 2; ++view) {
      const int x0 = 10 + 4 * 310 + view * 154;
      const Drawn d = drawn_in(*img, x0, top, 150, 200);
      ASSERT_GT(d.count, 200u) << name << " view " << view;
      EXPECT_GT(d.bottom - d.top, 160) << name << " view " << view << ": the body does not fill its panel";
      EXPECT_LT(d.right - d.left, 110) << name << " view " << view << ": a bone runs off the body";
    }
  // The change strip: its left arm row is dark, the other rows stay white. The strip's rows are
  // 16 pixels from y = 44 + 200 + 40, in the order of part_changes.
  const int strip_top = 284;
  auto darkness = [&](int row) {  // how red the row is (the strip's shades run from white to dark red)
    double sum = 0;
    for (int x = 100; x < change.w - 30; x += 7) {
      const unsigned char* p = change.at(x, strip_top + 16 * row + 8);
      sum += std::max(0, int(p[0]) - int(p[1]));
    }
    return sum;
  };
  EXPECT_GT(darkness(1), 1000) << "the left arm's change is not shown";
  for (int row : {0, 2, 3, 4}) EXPECT_EQ(darkness(row), 0) << "row " << row << " shows a change that did not happen";
}

TEST_F(WebTest, ViewOverlaysTheContentAndItsCameraTurns) {
  motion::write_bvh(swinging_clip(90, true), dir_ / "content.bvh");
  motion::write_bvh(with_left_arm_turned(swinging_clip(90, true), 60), dir_ / "generated.bvh");
  ASSERT_EQ(run(kEmovae + " view --overlay --bvh " + (dir_ / "content.bvh").string() + " --bvh " + (dir_ / "generated.bvh").string() +
                " --out " + (dir_ / "view.html").string() + " --size 300"),
            0);
  const std::string page = read_text(dir_ / "view.html");
  EXPECT_NE(page.find("\"under\""), std::string::npos) << "the content is not in the page";
  std::vector<Image> shots;
  for (const char* camera : {"az=-0.6&el=0.1", "az=0.9&el=0.6"}) {
    const fs::path png = dir_ / (std::string("cam") + std::to_string(shots.size()) + ".png");
    ASSERT_EQ(run(chromium("--window-size=800,480 --screenshot=" + png.string() + " 'file://" + (dir_ / "view.html").string() +
                           "#t=0.25&" + camera + "'")),
              0);
    shots.push_back(load_png(png));
    ASSERT_GT(shots.back().w, 0);
  }
  // One canvas (17, 48): the generated skeleton strong, the content's faint (pale blue or red
  // beneath), and another picture once the camera has turned.
  size_t strong = 0, faint = 0, differ = 0;
  for (int y = 50; y < 345; ++y)
    for (int x = 19; x < 315; ++x) {
      const unsigned char* p = shots[0].at(x, y);
      const int lo = std::min({p[0], p[1], p[2]}), hi = std::max({p[0], p[1], p[2]});
      strong += skeleton_pixel(p);
      faint += lo > 140 && hi - lo > 25 && hi - lo < 90;
      differ += std::memcmp(shots[0].at(x, y), shots[1].at(x, y), 3) != 0;
    }
  EXPECT_GT(strong, 300u);
  EXPECT_GT(faint, 300u) << "the content is not drawn under the generated clip";
  EXPECT_GT(differ, 500u) << "the camera did not turn";
  EXPECT_EQ(drawn_in(shots[0], 330, 50, 300, 295).count, 0u) << "a second canvas: the overlay is one clip";
}

// report.html opened offline: no error in its console, the tables are HTML tables, the
// pictures are embedded, and the player draws every clip.
TEST_F(WebTest, ReportPageOpensOfflineWithoutErrorsAndHoldsTheTables) {
  const motion::Motion content = swinging_clip(60, true), generated = with_left_arm_turned(content, 30);
  render::render_contact_sheet({{"content", &content}}, {2, 0.5, 0.0, 100}, dir_ / "sheet.png");
  const std::string markdown = "# Results (3 seeds)\n\n| | seeds | emotion (angles) |\n|---|---|---|\n| generated | 3 | 54.8% [51.8-58.9] |\n"
                               "| reference: real emotional takes | 1 | 93.2% |\n\nemotion: **shares** of clips.\n";
  render::write_report_page(dir_ / "report.html", "a study", markdown, {{"the sheet", dir_ / "sheet.png"}, {"absent", dir_ / "none.png"}},
                            {{"happy", "walk + happy", &content, &generated}, {"happy", "kick + happy", &content, &generated},
                             {"sad", "walk + sad", &content, &generated}});
  std::string page = read_text(dir_ / "report.html");
  for (const char* outside : {"http:", "https:", "<link", "src=\"file", "url(", "@import"})
    EXPECT_EQ(page.find(outside), std::string::npos) << "the page refers to something outside it: " << outside;
  EXPECT_NE(page.find("<td>generated</td><td>3</td><td>54.8% [51.8-58.9]</td>"), std::string::npos);
  EXPECT_NE(page.find("src=\"data:image/png;base64,iVBOR"), std::string::npos) << "the picture is not embedded";
  EXPECT_EQ(page.find("absent"), std::string::npos) << "a missing picture was named";
  // Errors and console.error calls are collected from the first script on, and shown after load.
  const std::string hook = "<head><script>window.seen = [];addEventListener('error', (e) => seen.push(e.message));"
                           "console.error = (...a) => seen.push(a.join(' '));addEventListener('load', () => setTimeout(() => {"
                           "const p = document.createElement('pre'); p.id = 'seen'; p.textContent = JSON.stringify(seen) + "
                           "' canvases ' + document.querySelectorAll('canvas').length; document.body.appendChild(p);}, 300));</script>";
  page.replace(page.find("<head>"), 6, hook);
  std::ofstream(dir_ / "hooked.html") << page;
  ASSERT_EQ(std::system((chromium("--virtual-time-budget=5000 --dump-dom 'file://" + (dir_ / "hooked.html").string() + "' > " +
                                  (dir_ / "dom.html").string() + " 2>/dev/null"))
                            .c_str()),
            0);
  const std::string dom = read_text(dir_ / "dom.html");
  EXPECT_NE(dom.find("<pre id=\"seen\">[] canvases 3</pre>"), std::string::npos) << dom.substr(dom.rfind("<pre"));
  EXPECT_NE(dom.find("<h3>happy</h3>"), std::string::npos);
}

TEST(SurveyTest, WilsonIntervalsAndAnswersThatNameTheirLine) {
  const auto i = eval::wilson(8, 10);
  EXPECT_DOUBLE_EQ(i.share, 0.8);
  EXPECT_NEAR(i.low, 0.4902, 1e-3);  // the textbook values for 8 of 10
  EXPECT_NEAR(i.high, 0.9433, 1e-3);
  EXPECT_EQ(eval::wilson(0, 0).n, 0u);
  const fs::path bad = fs::temp_directory_path() / ("emovae_answers_" + std::to_string(::getpid()) + ".csv");
  std::ofstream(bad) << "participant,trial,clip,answer_emotion,still_content,seconds\np,1,c001,joyful,yes,2\n";
  try {
    eval::read_answers({bad}, data::paper_styles());
    ADD_FAILURE() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(":2: field answer_emotion"), std::string::npos) << e.what();
  }
  fs::remove(bad);
}

}  // namespace
}  // namespace emovae
