// emovae survey: a perception study page of generated clips (and real takes as controls).
// emovae survey-results: the participants' answers tabulated beside the recognizers' verdicts.
#include <cstdio>

#include "host/cli/commands.h"
#include "host/eval/survey.h"
#include "host/io/atomic_file.h"
#include "host/motion/dataset.h"
#include "host/run/checkpoint.h"

namespace emovae::cli {

void add_survey_commands(CLI::App& app) {
  auto* survey = app.add_subcommand("survey", "A static page that asks people which emotion each generated clip conveys "
                                              "and whether it is still its content; answers as CSV");
  auto o = std::make_shared<eval::SurveyOptions>();
  auto data = std::make_shared<std::optional<std::string>>();
  auto styles = std::make_shared<StyleArgs>();
  auto model = std::make_shared<std::string>();
  survey->add_option("--from", o->from, "generated clips: a folder written by emovae generate --out-dir (its index.csv)")
      ->required();
  survey->add_option("--out", o->out, "the survey folder to write (index.html, manifest.csv, clips/)")->required();
  survey->add_option("--clips", o->clips, "generated clips to show")->capture_default_str();
  survey->add_option("--controls", o->controls, "real emotional takes shown among them, as controls")->capture_default_str();
  survey->add_option("--seed", o->seed, "seed of the choice and the order of the clips")->capture_default_str();
  survey->add_option("--title", o->title, "the page's title")->capture_default_str();
  survey->add_option("--data", *data, "data set folder, for the controls and the styles (default: EMOVAE_DATA)");
  add_style_options(*survey, *styles);
  survey->add_option("--model", *model, "the checkpoint that generated the clips: the styles to ask for are its own")
      ->excludes("--styles")
      ->excludes("--neutral");
  survey->callback([o, data, styles, model] {
    std::unique_ptr<motion::DatasetIndex> index;
    std::unique_ptr<eval::RealClips> real;
    const char* env = std::getenv("EMOVAE_DATA");
    if (!model->empty()) {
      o->styles = run::checkpoint_config(*model).styles;
      if (o->styles.size() < 2) throw std::runtime_error(*model + ": not a style-transfer checkpoint (it has no styles to ask for)");
    }
    if (o->controls > 0 || (*data && !(*data)->empty()) || (env && *env)) {
      index = std::make_unique<motion::DatasetIndex>(motion::scan_dataset(motion::data_root(*data)));
      if (model->empty()) o->styles = chosen_styles(*styles, *index);
      if (o->controls > 0) real = std::make_unique<eval::RealClips>(*index, o->styles);
    } else if (styles->given()) {
      o->styles = {styles->neutral};
      if (styles->styles.empty()) throw std::runtime_error("--styles: without a data set, name the styles");
      o->styles.insert(o->styles.end(), styles->styles.begin(), styles->styles.end());
    }
    const auto trials = eval::build_survey(*o, real.get());
    std::fprintf(stderr, "wrote %s: %zu clips in a seeded order; send participants index.html (it holds everything; "
                         "manifest.csv, which says what each clip is, stays with you); tabulate their answers with "
                         "emovae survey-results --survey %s answers*.csv\n",
                 (o->out / "index.html").c_str(), trials.size(), o->out.c_str());
  });

  auto* results = app.add_subcommand("survey-results", "Tabulate survey answers (CSV files from the survey page): "
                                                       "recognition per emotion with 95% intervals, beside the recognizers");
  struct ResultsArgs {
    std::filesystem::path survey;
    std::vector<std::filesystem::path> answers;
    std::optional<std::string> data;
    std::filesystem::path out;
  };
  auto r = std::make_shared<ResultsArgs>();
  results->add_option("--survey", r->survey, "the survey folder (its manifest.csv)")->required();
  results->add_option("answers", r->answers, "answer CSV files, one or more")->required();
  results->add_option("--data", r->data, "data set folder, for the recognizers' verdicts (default: EMOVAE_DATA; none: "
                                         "people only)");
  results->add_option("--out", r->out, "also write the table (Markdown) here");
  results->callback([r] {
    const data::StyleNames styles = eval::read_survey_styles(r->survey);
    const auto clips = eval::read_manifest(r->survey, styles);
    const auto answers = eval::read_answers(r->answers, styles);
    std::unique_ptr<motion::DatasetIndex> index;
    std::unique_ptr<eval::RealClips> real;
    std::unique_ptr<eval::Recognizers> recognizers;
    const char* env = std::getenv("EMOVAE_DATA");
    if ((r->data && !r->data->empty()) || (env && *env)) {
      index = std::make_unique<motion::DatasetIndex>(motion::scan_dataset(motion::data_root(r->data)));
      real = std::make_unique<eval::RealClips>(*index, styles);
      recognizers = std::make_unique<eval::Recognizers>(real->recognizers([](size_t) { return true; }));
    }
    const std::string table =
        eval::tabulate_survey(clips, answers, styles, recognizers.get(), index ? index->contents : std::vector<std::string>{});
    std::printf("%s", table.c_str());
    if (!r->out.empty()) io::write_table_atomically(r->out, table);
  });
}

}  // namespace emovae::cli
