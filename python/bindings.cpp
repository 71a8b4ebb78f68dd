// emovae._emovae: the C++ library bound for Python (pybind11). Motions, the data set, models,
// generation, training and evaluation, each a thin layer over the same functions the command
// line calls, so that results and error messages are the command line's. The package's
// __init__.py re-exports this module; its docstrings are the reference (and __init__.pyi).
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstdio>

#include "host/eval/evaluation.h"
#include "host/eval/sweep.h"
#include "host/io/file_lock.h"
#include "host/io/input_file.h"
#include "host/motion/dataset.h"
#include "host/motion/features.h"
#include "host/motion/foot_contact.h"
#include "host/motion/joint_map.h"
#include "host/motion/kinematics.h"
#include "host/motion/retarget.h"
#include "host/run/batch_plan.h"
#include "host/run/checkpoint.h"
#include "host/run/emotion_track.h"
#include "host/run/safetensors.h"
#include "host/run/trainer.h"

namespace py = pybind11;
namespace fs = std::filesystem;
using namespace emovae;
using namespace pybind11::literals;

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

// A Python JSON value from nlohmann's, through the json module (configurations are small).
py::object to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

FloatArray channels_of(const motion::Motion& m) {
  const size_t columns = m.skeleton.channel_count();
  FloatArray out({m.frame_count, columns});
  float* dst = out.mutable_data();
  for (size_t i = 0; i < m.values.size(); ++i) dst[i] = float(m.values[i]);
  return out;
}

double checked_frame_time(double frame_time) {
  if (!(frame_time > 0) || !std::isfinite(frame_time)) throw py::value_error("frame_time: expected seconds > 0");
  return frame_time;
}

void set_channels(motion::Motion& m, const py::array_t<double, py::array::c_style | py::array::forcecast>& values) {
  const size_t columns = m.skeleton.channel_count();
  if (values.ndim() != 2 || size_t(values.shape(1)) != columns)
    throw py::value_error("channels: expected an array [frames, " + std::to_string(columns) + "] (the skeleton's channels)");
  const double* src = values.data();
  for (py::ssize_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(src[i])) throw py::value_error("channels: element " + std::to_string(i) + " is not finite");
  m.frame_count = size_t(values.shape(0));
  m.values.assign(src, src + values.size());
}

// Forward kinematics of every frame: [frames, joints, 3], centimetres, Y up.
FloatArray positions_of(const motion::Motion& m) {
  const size_t joints = m.skeleton.joints.size();
  FloatArray out({m.frame_count, joints, size_t(3)});
  float* dst = out.mutable_data();
  for (size_t f = 0; f < m.frame_count; ++f) {
    const motion::Pose pose = motion::forward_kinematics(m.skeleton, m.frame(f));
    for (size_t j = 0; j < joints; ++j)
      for (int k = 0; k < 3; ++k) *dst++ = float(pose.joints[j][k]);
  }
  return out;
}

FloatArray features_of(const motion::Motion& m) {
  const auto layout = motion::feature_layout(m.skeleton);
  auto values = motion::motion_features(m, layout);
  FloatArray out({m.frame_count, layout.feature_count()});
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

motion::Motion from_features(const FloatArray& features, const motion::Motion& trajectory) {
  const auto layout = motion::feature_layout(trajectory.skeleton);
  if (features.ndim() != 2 || size_t(features.shape(1)) != layout.feature_count())
    throw py::value_error("features: expected an array [frames, " + std::to_string(layout.feature_count()) +
                          "] (cos, sin of each rotation channel of the trajectory's skeleton)");
  std::vector<float> values(features.data(), features.data() + features.size());
  return motion::motion_from_features(values, size_t(features.shape(0)), trajectory, layout);
}

// A clip argument is a Motion or the path of a BVH file (str or os.PathLike): its path, or none
// for a Motion; anything else is refused.
std::optional<std::string> clip_path(const py::handle& clip, const char* what) {
  if (py::isinstance<motion::Motion>(clip)) return std::nullopt;
  if (py::isinstance<py::str>(clip) || py::hasattr(clip, "__fspath__"))
    return py::str(py::module_::import("os").attr("fspath")(clip)).cast<std::string>();
  throw py::type_error(std::string(what) + ": expected an emovae.Motion or the path of a BVH file");
}

struct Model {
  std::unique_ptr<nn::Backend> backend;  // before the model: destroyed after it
  std::string backend_reason;
  std::unique_ptr<model::Model> model;
  run::TrainingState state;
  fs::path path;
};

std::shared_ptr<Model> load_model(const fs::path& path, const std::string& backend, const std::string& device, int threads) {
  io::require_file(path, "", "a checkpoint");
  auto m = std::make_shared<Model>();
  auto chosen = nn::choose_backend({backend, device, false, threads});
  m->backend = std::move(chosen.backend);
  m->backend_reason = chosen.why;
  auto loaded = run::load_model(*m->backend, path);
  m->model = std::move(loaded.model);
  m->state = loaded.state;
  m->path = path;
  return m;
}

// One generation request: (content, style[, emotion[, alpha]]) or a dict with those keys.
struct Request {
  py::object content, style = py::none(), emotion = py::none(), alpha = py::none();  // style None: the model's own
};

Request request_of(const py::handle& item, size_t k) {
  Request r;
  if (py::isinstance<py::dict>(item)) {
    py::dict d = py::reinterpret_borrow<py::dict>(item);
    for (auto [key, value] : d) {
      const std::string name = py::str(key);
      if (name == "content") r.content = py::reinterpret_borrow<py::object>(value);
      else if (name == "style") r.style = py::reinterpret_borrow<py::object>(value);
      else if (name == "emotion") r.emotion = py::reinterpret_borrow<py::object>(value);
      else if (name == "alpha") r.alpha = py::reinterpret_borrow<py::object>(value);
      else throw py::value_error("pairs[" + std::to_string(k) + "]: unknown key '" + name + "' (content, style, emotion, alpha)");
    }
    if (!r.content || (r.style.is_none() && r.emotion.is_none()))
      throw py::value_error("pairs[" + std::to_string(k) + "]: needs content and style, or content and emotion");
    return r;
  }
  py::sequence s = py::reinterpret_borrow<py::sequence>(item);
  if (s.size() < 2 || s.size() > 4)
    throw py::value_error("pairs[" + std::to_string(k) + "]: expected (content, style[, emotion[, alpha]])");
  r.content = s[0];
  r.style = s[1];
  if (s.size() > 2) r.emotion = s[2];
  if (s.size() > 3) r.alpha = s[3];
  return r;
}

// One key of a track given in Python: (seconds, what[, intensity]), `what` an emotion or a clip.
struct KeyTuple {
  double seconds;
  py::object what;
  std::optional<float> intensity;
};
KeyTuple key_tuple(const py::handle& item, const std::string& where, const char* what) {
  const std::string expected = std::string("expected a key (seconds, ") + what + "[, intensity])";
  if (!py::isinstance<py::sequence>(item) || py::isinstance<py::str>(item) || py::len(item) < 2 || py::len(item) > 3)
    throw py::value_error(where + ": " + expected);
  py::sequence key = py::reinterpret_borrow<py::sequence>(item);
  try {
    KeyTuple t{key[0].cast<double>(), key[1], std::nullopt};
    if (py::len(key) == 3) t.intensity = key[2].cast<float>();
    return t;
  } catch (const py::cast_error&) {
    throw py::value_error(where + ": " + expected + " with numbers for seconds and intensity");
  }
}

// A track given in Python: a string ("normal@0,sad@1.5", as on the command line) or a list of
// (seconds, name[, intensity]) tuples; none for a single name.
std::optional<std::vector<run::TrackKey>> track_of(const py::object& given, const std::string& what) {
  if (py::isinstance<py::str>(given)) {
    const std::string text = py::str(given);
    if (!run::is_track(text)) return std::nullopt;
    return run::parse_track(text, what);
  }
  if (!py::isinstance<py::sequence>(given) || py::isinstance<py::array>(given)) return std::nullopt;
  std::vector<run::TrackKey> keys;
  size_t k = 0;
  for (const auto& item : py::reinterpret_borrow<py::sequence>(given)) {
    const KeyTuple key = key_tuple(item, what + "[" + std::to_string(k++) + "]", "name");
    keys.push_back({py::isinstance<motion::Motion>(key.what) ? "" : py::str(key.what).cast<std::string>(), key.seconds,
                    key.intensity});
  }
  run::check_track(keys, what);
  return keys;
}

std::vector<motion::Motion> generate_many(Model& m, const py::iterable& items, float default_alpha, std::optional<float> gain,
                                          bool sample, uint64_t seed, const std::optional<fs::path>& joint_map,
                                          bool foot_contact) {
  if (!m.model->config().is_stylizer())
    throw std::runtime_error(m.path.string() + ": is an " + model::to_string(m.model->config().kind) +
                             " checkpoint; generation needs a style-transfer model (emovae train)");
  std::vector<motion::Motion> clips;
  std::vector<std::string> names;  // what errors call each clip: its path, or "the content Motion"
  std::vector<run::ClipPair> pairs;
  std::map<std::string, size_t> by_path;  // a file given twice is read once
  auto add = [&](const py::object& clip, const char* what) {
    const auto path = clip_path(clip, what);
    if (!path) {
      clips.push_back(clip.cast<motion::Motion>());
      names.push_back(std::string("the ") + what + " Motion");
      return clips.size() - 1;
    }
    if (auto it = by_path.find(*path); it != by_path.end()) return it->second;
    io::require_file(*path, what, "a BVH file");
    clips.push_back(motion::read_bvh(*path));
    names.push_back(*path);
    return by_path[*path] = clips.size() - 1;
  };
  size_t k = 0;
  for (const auto& item : items) {
    Request r = request_of(item, k);
    const std::string where = "pairs[" + std::to_string(k++) + "]";
    run::ClipPair pair;
    pair.content = add(r.content, "content");
    const auto& styles = m.model->config().styles;
    pair.alpha = r.alpha.is_none() ? default_alpha : r.alpha.cast<float>();
    if (py::isinstance<py::array>(r.emotion)) {  // per-frame weights over the model's styles
      if (!r.style.is_none()) throw py::value_error(where + ": per-frame style weights take no style clip");
      const auto weights = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(r.emotion);
      const size_t frames = clips[pair.content].frame_count;
      if (!weights || weights.ndim() != 2 || size_t(weights.shape(0)) != frames || size_t(weights.shape(1)) != styles.size())
        throw py::value_error(where + ": emotion weights: expected an array of " + std::to_string(frames) + " x " +
                              std::to_string(styles.size()) + " (the content's frames x the model's styles " +
                              data::styled_list(styles) + ", " + styles[0] + ")");
      pair.style_weights.assign(weights.data(), weights.data() + weights.size());
      pairs.push_back(pair);
      continue;
    }
    if (auto keys = track_of(r.emotion, where + ": emotion")) {  // emotions along the clip
      if (!r.style.is_none())
        throw py::value_error(where + ": emotion: a track of emotions takes the styles the model stores, not a style clip; "
                              "give style clips along the clip as style=[(seconds, clip), ...]");
      const auto emotions = run::key_emotions(*keys, styles, where + ": emotion");
      for (size_t i = 0; i < keys->size(); ++i)
        pair.track.push_back({(*keys)[i].seconds, run::kNoStyleClip, emotions[i], (*keys)[i].intensity});
    } else if (py::isinstance<py::sequence>(r.style) && !py::isinstance<py::str>(r.style)) {  // style clips along it
      const std::string fixed = r.emotion.is_none() ? "" : py::str(r.emotion).cast<std::string>();
      size_t i = 0;
      for (const auto& item : py::reinterpret_borrow<py::sequence>(r.style)) {
        const std::string at = where + ": style[" + std::to_string(i++) + "]";
        const KeyTuple key = key_tuple(item, at, "clip");
        run::StyleKey<size_t> k{key.seconds, add(key.what, "style"), 0, key.intensity};
        if (fixed.empty() && py::isinstance<motion::Motion>(key.what))
          throw py::value_error(at + ": give emotion= when a style is a Motion (its emotion is read from a file's name)");
        k.emotion = run::style_emotion(names[k.style], fixed, at, styles);
        pair.track.push_back(k);
      }
      std::vector<run::TrackKey> times;
      for (const auto& k : pair.track) times.push_back({names[k.style], k.seconds, k.intensity});
      run::check_track(times, where + ": style");
    }
    if (!pair.track.empty()) {
      pairs.push_back(pair);
      continue;
    }
    const std::string emotion = r.emotion.is_none() ? "" : py::str(r.emotion).cast<std::string>();
    if (r.style.is_none()) {  // the style the model stores for the emotion
      if (emotion.empty()) throw py::value_error(where + ": give emotion= (or a style clip)");
      pair.style = run::kNoStyleClip;
      pair.emotion = run::style_emotion("", emotion, where, m.model->config().styles);
    } else {
      pair.style = add(r.style, "style");
      if (emotion.empty() && py::isinstance<motion::Motion>(r.style))
        throw py::value_error(where + ": give emotion= when the style is a Motion (its emotion is read from a file's name)");
      pair.emotion = run::style_emotion(names[pair.style], emotion, where, m.model->config().styles);
    }
    pairs.push_back(pair);
  }
  if (pairs.empty()) throw py::value_error("generate_many: no pairs");
  if (joint_map) io::require_file(*joint_map, "joint_map", "a JSON joint map");
  run::GenerationSettings settings{sample, seed, m.state.skeleton, gain, m.state.rig, joint_map.value_or(fs::path()), {},
                                   foot_contact};
  settings.style_statistics = m.state.style_statistics;
  return run::generate(*m.model, clips, names, pairs, settings);
}

// `motion` on another skeleton: `target`, a Skeleton (in its rest pose, at the motion's frame
// rate) or a Motion (its first frame the reference pose, its frame rate the output's).
motion::Motion retarget(const motion::Motion& motion, const py::object& target, const std::optional<fs::path>& joint_map) {
  motion::RigPose to;
  if (py::isinstance<motion::Motion>(target)) {
    const auto& t = target.cast<const motion::Motion&>();
    if (t.frame_count == 0) throw py::value_error("target: the Motion has no frames (its first is the reference pose)");
    to.pose = {t.skeleton, t.frame_time, 1, std::vector<double>(t.frame(0), t.frame(0) + t.skeleton.channel_count())};
    to.map = motion::find_joint_map(t.skeleton, "the target skeleton");
  } else if (py::isinstance<motion::Skeleton>(target)) {
    const auto& skeleton = target.cast<const motion::Skeleton&>();
    to = motion::reference_pose({skeleton, motion.frame_time, 0, {}}, motion::find_joint_map(skeleton, "the target skeleton"));
  } else {
    throw py::type_error("target: expected a Skeleton or a Motion");
  }
  if (motion.frame_count == 0) throw py::value_error("motion: it has no frames");
  if (joint_map) io::require_file(*joint_map, "joint_map", "a JSON joint map");
  motion::JointMap map = joint_map ? motion::read_joint_map(*joint_map, to.pose.skeleton, to.map, motion.skeleton)
                                   : motion::find_joint_map(motion.skeleton, "the motion");
  return motion::Retargeting(motion::reference_pose(motion, std::move(map)), to).apply(motion);
}

// emovae train / train-evaluator: to `epochs` epochs into `out`, resumed where `out` exists.
py::list train(const fs::path& out, const std::optional<std::string>& data, const std::optional<std::string>& variant,
               bool evaluator, uint32_t epochs, uint32_t batch, uint64_t seed, const std::optional<fs::path>& log,
               const std::vector<std::string>& hold_out, const std::vector<std::string>& styles, const std::string& neutral,
               const model::ModelOverrides& overrides, const std::string& backend, const std::string& device, int threads,
               const std::function<void(py::dict)>& progress) {
  if (evaluator && variant) throw py::value_error("variant: the evaluator has no variants");
  const model::ModelConfig config = overrides.applied_to(
      evaluator ? model::ModelConfig::evaluator() : eval::parse_variants({variant.value_or(eval::kDefaultVariant)}).front().config);
  const io::FileLock lock(out, "training into");  // as emovae train: one run per checkpoint
  auto index = motion::scan_dataset(motion::data_root(data));
  // A resumed style model keeps its own styles unless told others (which the trainer refuses).
  const bool stored_styles = !evaluator && fs::exists(out) && styles.empty() && neutral == "normal";
  run::TrainingData training = run::load_training_data(
      index, {stored_styles ? run::checkpoint_config(out).styles : motion::choose_styles(index, styles, neutral), hold_out});
  auto chosen = nn::choose_backend({backend, device, false, threads});
  // Resuming a checkpoint of another model is refused by the trainer, naming the setting.
  model::Model model(*chosen.backend, run::conditioned_on(config, training));
  run::Trainer trainer(model, training, run::resumable_options(epochs, batch, seed, out, log));
  py::list records;
  bool interrupted_by_python = false;
  trainer.on_epoch = [&](const run::EpochRecord& r) {
    py::dict d("epoch"_a = r.epoch, "epochs"_a = epochs, "step"_a = r.step, "loss"_a = r.total, "terms"_a = r.terms,
               "pairs_per_second"_a = r.pairs_per_second, "seconds"_a = r.seconds, "backend"_a = chosen.backend->describe());
    records.append(d);
    if (progress) progress(d);
    // Ctrl-C in Python: stop after this step, with a checkpoint, as the command line does.
    if (PyErr_CheckSignals() != 0) {
      interrupted_by_python = true;
      run::Trainer::request_stop();
    }
  };
  trainer.run();
  if (interrupted_by_python) throw py::error_already_set();  // KeyboardInterrupt, the checkpoint saved
  return records;
}

std::string evaluate(const std::vector<fs::path>& models, const fs::path& evaluator, const std::optional<std::string>& data,
                     const fs::path& out_dir, float alpha, std::optional<float> gain, bool foot_contact, bool write_clips,
                     const std::string& format,
                     const std::string& backend, const std::string& device, int threads,
                     const std::function<void(const std::string&)>& progress) {
  if (models.empty()) throw py::value_error("models: give at least one style-transfer checkpoint");
  for (const auto& m : models) io::require_file(m, "", "a style-transfer checkpoint");
  io::require_file(evaluator, "evaluator", "an evaluator checkpoint");
  auto chosen = nn::choose_backend({backend, device, false, threads});
  auto index = motion::scan_dataset(motion::data_root(data));
  return eval::evaluate_checkpoints(*chosen.backend, index, models, evaluator, alpha, {gain, foot_contact}, out_dir,
                                    write_clips ? out_dir / "clips" : fs::path(), format,
                                    progress ? progress : [](const std::string&) {});
}

}  // namespace

PYBIND11_MODULE(_emovae, m) {
  m.doc() = "emovae: emotional motion style transfer (the C++ library, bound with pybind11)";

  // Errors arrive with the command line's messages; the kinds of bad input get their own types.
  static py::exception<std::runtime_error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<motion::BvhError> bvh_error(m, "BvhError", error.ptr());
  static py::exception<motion::DatasetError> dataset_error(m, "DatasetError", error.ptr());
  static py::exception<run::SafetensorsError> checkpoint_error(m, "CheckpointError", error.ptr());
  static py::exception<run::TrainingError> training_error(m, "TrainingError", error.ptr());
  static py::exception<motion::JointMapError> joint_map_error(m, "JointMapError", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const py::builtin_exception&) {
      throw;  // ValueError, TypeError, IndexError: pybind11's own translator
    } catch (const motion::BvhError& e) {
      bvh_error(e.what());
    } catch (const motion::DatasetError& e) {
      dataset_error(e.what());
    } catch (const run::SafetensorsError& e) {
      checkpoint_error(e.what());
    } catch (const motion::JointMapError& e) {
      joint_map_error(e.what());
    } catch (const run::TrainingError& e) {
      training_error(e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::runtime_error& e) {
      error(e.what());
    }
  });

  py::class_<motion::Skeleton>(m, "Skeleton", "A BVH hierarchy: joints in file order (a parent before its children).")
      .def_property_readonly(
          "names", [](const motion::Skeleton& s) {
            std::vector<std::string> v;
            for (const auto& j : s.joints) v.push_back(j.name);
            return v;
          },
          "joint names, in file order")
      .def_property_readonly(
          "parents", [](const motion::Skeleton& s) {
            std::vector<int> v;
            for (const auto& j : s.joints) v.push_back(j.parent);
            return v;
          },
          "each joint's parent index (-1 for a root)")
      .def_property_readonly(
          "offsets", [](const motion::Skeleton& s) {
            py::array_t<double> a({s.joints.size(), size_t(3)});
            double* d = a.mutable_data();
            for (const auto& j : s.joints)
              for (int k = 0; k < 3; ++k) *d++ = j.offset[k];
            return a;
          },
          "OFFSET of each joint, numpy float64 [joints, 3]")
      .def_property_readonly(
          "channel_order", [](const motion::Skeleton& s) {
            std::vector<std::vector<std::string>> v;
            for (const auto& j : s.joints) {
              v.emplace_back();
              for (auto c : j.channels) v.back().push_back(motion::channel_name(c));
            }
            return v;
          },
          "each joint's CHANNELS in file order, e.g. ['Zrotation', 'Xrotation', 'Yrotation']")
      .def_property_readonly(
          "end_sites", [](const motion::Skeleton& s) {
            std::vector<std::optional<std::array<double, 3>>> v;
            for (const auto& j : s.joints)
              v.push_back(j.has_end_site ? std::optional(std::array{j.end_site.x, j.end_site.y, j.end_site.z}) : std::nullopt);
            return v;
          },
          "each joint's End Site offset, or None")
      .def_property_readonly("channel_count", &motion::Skeleton::channel_count, "channels per frame")
      .def("__len__", [](const motion::Skeleton& s) { return s.joints.size(); })
      .def("__repr__", [](const motion::Skeleton& s) {
        return "<emovae.Skeleton: " + std::to_string(s.joints.size()) + " joints, " + std::to_string(s.channel_count()) +
               " channels>";
      });

  py::class_<motion::Motion>(m, "Motion", "A BVH motion: a skeleton, its frames of channel values, the frame time.")
      .def(py::init([](const motion::Skeleton& skeleton, const py::array_t<double, py::array::c_style | py::array::forcecast>& channels,
                       double frame_time) {
             motion::Motion mo;
             mo.skeleton = skeleton;
             mo.frame_time = checked_frame_time(frame_time);
             set_channels(mo, channels);
             return mo;
           }),
           "skeleton"_a, "channels"_a, "frame_time"_a = 1.0 / 30.0,
           "A motion of `skeleton` from channel values [frames, skeleton.channel_count].")
      .def_property("channels", &channels_of, &set_channels,
                    "channel values, numpy float32 [frames, channels], in the file's column order (a copy; assign to "
                    "replace the frames)")
      .def_property(
          "frame_time", [](const motion::Motion& mo) { return mo.frame_time; },
          [](motion::Motion& mo, double frame_time) { mo.frame_time = checked_frame_time(frame_time); },
          "seconds per frame")
      .def_readonly("frame_count", &motion::Motion::frame_count, "frames")
      .def_readonly("skeleton", &motion::Motion::skeleton, "the hierarchy")
      .def_property_readonly(
          "duration", [](const motion::Motion& mo) { return double(mo.frame_count) * mo.frame_time; }, "seconds")
      .def("positions", &positions_of, "world positions of every joint by forward kinematics: numpy float32 [frames, joints, 3]")
      .def("features", &features_of, "the model's features of each frame: numpy float32 [frames, 2 x rotation channels]")
      .def("write_bvh", [](const motion::Motion& mo, const fs::path& path) { motion::write_bvh(mo, path); }, "path"_a,
           "Write as BVH (to a temporary file, then renamed). Values read from a file are written back exactly.")
      .def("copy", [](const motion::Motion& mo) { return mo; }, "an independent copy")
      .def("__repr__", [](const motion::Motion& mo) {
        char b[160];
        std::snprintf(b, sizeof b, "<emovae.Motion: %zu frames at %.4g s, %zu joints>", mo.frame_count, mo.frame_time,
                      mo.skeleton.joints.size());
        return std::string(b);
      });

  m.def("retarget", &retarget, "motion"_a, "target"_a, "joint_map"_a = py::none(),
        "`motion` on another humanoid skeleton, by global orientations with a rest-pose correction per joint: `target` "
        "a Skeleton (its rest pose the reference) or a Motion (its first frame the reference, its frame rate the "
        "output's; Model.rig for the model's). joint_map: a JSON file from the target's joint names to the motion's "
        "(null for a joint it lacks); else built in (Mixamo, CMU, mocapbank, Bandai-Namco) or guessed. Joints outside the "
        "map take the target's reference pose. A map that cannot be made raises JointMapError.");
  m.def(
      "foot_skate",
      [](const motion::Motion& clip, const std::optional<motion::Motion>& content) {
        const motion::Motion& planted_in = content ? *content : clip;
        if (!clip.skeleton.same_layout(planted_in.skeleton) || clip.frame_count != planted_in.frame_count)
          throw py::value_error("content: expected a Motion of the clip's skeleton and length (" +
                                std::to_string(clip.frame_count) + " frames), got " +
                                std::to_string(planted_in.frame_count) + " frames");
        const motion::Feet feet = motion::find_feet(planted_in, motion::find_joint_map(planted_in.skeleton, "the content"));
        return motion::foot_skate(clip, feet, motion::planted_frames(planted_in, feet));
      },
      "clip"_a, "content"_a = py::none(),
      "Planted-foot skate: the mean horizontal speed of `clip`'s toes over the frames where `content` (default: the "
      "clip itself) has a foot planted (its toe within 4 cm of its lowest and slower than 20 cm/s, both scaled by "
      "the leg's length against Bandai-Namco's 80.07 cm), in the clip's units per second; NaN where no foot is "
      "planted. Feet are found by the joint map (JointMapError where they cannot be).");
  m.def("read_bvh", [](const fs::path& path) { return motion::read_bvh(path); }, "path"_a,
        "Read a BVH file; a malformed one raises BvhError naming the file and the line.");
  m.def("parse_bvh", &motion::parse_bvh, "text"_a, "name"_a = "<text>", "Parse BVH text (errors name `name` and the line).");
  m.def("features", &features_of, "motion"_a,
        "The model's features of each frame of `motion`: (cos, sin) of every rotation channel, numpy float32 [frames, F].");
  m.def("from_features", &from_features, "features"_a, "trajectory"_a,
        "The inverse of features(): a Motion of `trajectory`'s skeleton with angles atan2(sin, cos) and `trajectory`'s "
        "position channels (held at its last frame if the features are longer).");

  py::class_<motion::MotionEntry>(m, "Clip", "A motion of the data set: its file and labels.")
      .def_property_readonly("path", [](const motion::MotionEntry& e) { return e.bvh; })
      .def_readonly("content", &motion::MotionEntry::content)
      .def_readonly("style", &motion::MotionEntry::style)
      .def_readonly("id", &motion::MotionEntry::id)
      .def_property_readonly("name", &motion::MotionEntry::name)
      .def("load", [](const motion::MotionEntry& e) { return motion::read_bvh(e.bvh); }, "read its BVH file")
      .def("__repr__", [](const motion::MotionEntry& e) { return "<emovae.Clip " + e.name() + ">"; });

  py::class_<motion::DatasetIndex>(m, "Dataset", "A data set folder (data/*.bvh, data/*.json, cfg/): its clips and labels.")
      .def(py::init([](const std::optional<std::string>& path) { return motion::scan_dataset(motion::data_root(path)); }),
           "path"_a = py::none(), "The folder `path`, or without it the EMOVAE_DATA environment variable's.")
      .def_readonly("root", &motion::DatasetIndex::root)
      .def_readonly("contents", &motion::DatasetIndex::contents, "content labels (cfg/content_label.txt)")
      .def_readonly("styles", &motion::DatasetIndex::styles, "style labels (cfg/style_label.txt)")
      .def_readonly("clips", &motion::DatasetIndex::motions, "every motion, sorted by file name")
      .def_readonly("notes", &motion::DatasetIndex::notes, "things skipped on purpose")
      .def("select", &motion::DatasetIndex::select, "styles"_a, "contents"_a = std::vector<std::string>{},
           "The clips of these styles (and, if given, these contents).")
      .def("__len__", [](const motion::DatasetIndex& d) { return d.motions.size(); })
      .def("__getitem__", [](const motion::DatasetIndex& d, py::ssize_t i) {
        const auto n = py::ssize_t(d.motions.size());
        if (i < 0) i += n;
        if (i < 0 || i >= n) throw py::index_error("clip index out of range");
        return d.motions[size_t(i)];
      })
      .def("__repr__", [](const motion::DatasetIndex& d) {
        return "<emovae.Dataset " + d.root.string() + ": " + std::to_string(d.motions.size()) + " clips>";
      });

  py::class_<Model, std::shared_ptr<Model>>(m, "Model", "A trained checkpoint on a backend (emovae.load_model).")
      .def_property_readonly("config", [](const Model& mo) { return to_python(mo.model->config().to_json()); },
                             "the model's configuration, as stored in the checkpoint")
      .def_property_readonly("path", [](const Model& mo) { return mo.path; })
      .def_property_readonly("backend", [](const Model& mo) { return mo.backend->describe(); }, "the backend and device")
      .def_property_readonly("backend_reason", [](const Model& mo) { return mo.backend_reason; }, "why that backend")
      .def_property_readonly("skeleton_signature", [](const Model& mo) { return mo.state.skeleton; },
                             "the skeleton it was trained on (joint names, parents, channels, as JSON text)")
      .def_property_readonly("epochs", [](const Model& mo) { return mo.state.epoch; }, "epochs trained")
      .def_property_readonly("styles", [](const Model& mo) { return mo.model->config().styles; },
                             "the labels it is conditioned on, the neutral style first (empty for the evaluator)")
      .def(
          "generate",
          [](Model& mo, py::object content, py::object style, py::object emotion, float alpha, std::optional<float> gain,
             bool sample, uint64_t seed, const std::optional<fs::path>& joint_map, bool foot_contact) {
            py::list one;
            one.append(py::make_tuple(content, style, emotion, alpha));
            return generate_many(mo, one, alpha, gain, sample, seed, joint_map, foot_contact).front();
          },
          "content"_a, "style"_a = py::none(), "emotion"_a = py::none(), "alpha"_a = 0.3f, "gain"_a = py::none(), "sample"_a = false,
          "seed"_a = 1, "joint_map"_a = py::none(), "foot_contact"_a = true,
          "`content` performed with the emotion of `style` (each a Motion or a BVH path), as emovae generate: "
          "emotion defaults to the style file's name; without a style, emotion= alone takes the style the model "
          "stores for it (no clip needed); gain defaults to the model's own. Emotion along the clip: "
          "emotion=[(0.0, \"normal\"), (1.5, \"sad\"), (4.0, \"happy\", 0.5)] (keys at seconds, an optional intensity "
          "each, linear between keys, held before the first and after the last; normal: the content as it is), the "
          "same as a string \"normal@0,sad@1.5,happy*0.5@4\", or an array of per-frame weights over the model's "
          "styles (frames x styles, rows summing to 1); style clips along it: style=[(0.0, clip_a), (2.0, clip_b)]. Clips of another humanoid skeleton are "
          "retargeted onto the model's (joint_map: a JSON map file, else built in or guessed) and the result is on the "
          "content's own skeleton. foot_contact=False keeps the content's root path as it is (by default the hips "
          "follow the generated legs and IK holds each foot where the content plants it, as emovae generate does).")
      .def("generate_many", &generate_many, "pairs"_a, "alpha"_a = 0.3f, "gain"_a = py::none(), "sample"_a = false,
           "seed"_a = 1, "joint_map"_a = py::none(), "foot_contact"_a = true,
           "Many pairs in one device pass, as emovae generate --batch-plan: each pair (content, style[, emotion[, alpha]]) "
           "or a dict with those keys (style None or left out: the style the model stores for the emotion); returns "
           "the Motions in order.")
      .def_property_readonly(
          "rig",
          [](const Model& mo) -> std::optional<motion::Motion> {
            if (mo.state.rig.empty()) return std::nullopt;
            return motion::parse_bvh(mo.state.rig, mo.path.string() + " (rig)");
          },
          "its skeleton in a typical pose of its data (one frame), what clips of other skeletons are retargeted onto; "
          "None for a checkpoint written before retargeting")
      .def("__repr__", [](const Model& mo) {
        return "<emovae.Model " + mo.path.string() + ": " + model::to_string(mo.model->config().kind) + " on " +
               mo.backend->describe() + ">";
      });

  m.def("load_model", &load_model, "path"_a, "backend"_a = "auto", "device"_a = "", "threads"_a = 0,
        "Load a checkpoint (emovae train) onto a backend: 'auto' (Vulkan on a GPU, else the Eigen CPU reference), "
        "'vulkan' or 'cpu'. A damaged checkpoint raises CheckpointError naming the tensor.");
  m.def(
      "train",
      [](const fs::path& out, const std::optional<std::string>& data, const std::optional<std::string>& variant, bool evaluator,
         uint32_t epochs, uint32_t batch, uint64_t seed, const std::optional<fs::path>& log, const std::vector<std::string>& hold_out,
         const std::vector<std::string>& styles, const std::string& neutral, std::optional<std::string> objective, std::optional<float> mixed_weight, std::optional<float> learning_rate,
         std::optional<float> beta, std::optional<float> alpha, std::optional<uint32_t> window, std::optional<bool> residual,
         std::optional<float> critic_weight, std::optional<std::string> critic_input, std::optional<std::string> critic_training,
         std::optional<float> cycle_weight, std::optional<float> smooth_weight, std::optional<float> penalty_gamma,
         const std::string& backend, const std::string& device, int threads, const std::function<void(py::dict)>& progress) {
        return train(out, data, variant, evaluator, epochs, batch, seed, log, hold_out, styles, neutral,
                     {.objective = objective, .mixed_weight = mixed_weight, .learning_rate = learning_rate, .beta = beta,
                      .alpha = alpha, .critic_weight = critic_weight, .cycle_weight = cycle_weight,
                      .smooth_weight = smooth_weight, .penalty_gamma = penalty_gamma, .window = window, .residual = residual, .critic_input = critic_input,
                      .critic_training = critic_training},
                     backend, device, threads, progress);
      },
      "out"_a, "data"_a = py::none(), "variant"_a = py::none(), "evaluator"_a = false, "epochs"_a = 200, "batch"_a = 256,
      "seed"_a = 1, "log"_a = py::none(), "hold_out"_a = std::vector<std::string>{}, "styles"_a = std::vector<std::string>{},
      "neutral"_a = "normal", "objective"_a = py::none(),
      "mixed_weight"_a = py::none(), "learning_rate"_a = py::none(), "beta"_a = py::none(), "alpha"_a = py::none(),
      "window"_a = py::none(), "residual"_a = py::none(), "critic_weight"_a = py::none(), "critic_input"_a = py::none(), "critic_training"_a = py::none(),
      "cycle_weight"_a = py::none(), "smooth_weight"_a = py::none(), "penalty_gamma"_a = py::none(), "backend"_a = "auto", "device"_a = "", "threads"_a = 0,
      "progress"_a = nullptr,
      "emovae train (or, with evaluator=True, train-evaluator): to `epochs` epochs into the checkpoint `out`, resuming "
      "where it exists. `variant` (default: emovae.default_variant) with any of objective, mixed_weight, learning_rate, "
      "beta, alpha, window, residual, critic_weight, critic_input, critic_training, cycle_weight, smooth_weight (the temporal "
      "and style-code models'), penalty_gamma (the style-code adversary's R1 weight) set instead of its own, as the command line's flags; hold_out: contents whose "
      "styled takes are left out; styles, neutral: the labels the model is conditioned on, as --styles and --neutral "
      "(default: the paper's four emotions on Bandai-Namco-1, else all the data set's styles). `progress(record)` is called after each epoch with a dict (epoch, epochs, step, loss, "
      "terms, pairs_per_second, seconds, backend); the records are returned. Ctrl-C saves and raises KeyboardInterrupt.");
  m.def("evaluate", &evaluate, "models"_a, "evaluator"_a, "data"_a = py::none(), "out_dir"_a = "evaluation", "alpha"_a = 0.3f,
        "gain"_a = py::none(), "foot_contact"_a = true, "write_clips"_a = false, "format"_a = "png", "backend"_a = "auto", "device"_a = "",
        "threads"_a = 0, "progress"_a = nullptr,
        "emovae evaluate: each model (one per seed) generates and scores the table workload (Bandai-Namco-1: the paper's); writes the reports "
        "into out_dir and returns report.md's text (results.csv holds the figures). `progress(line)` is called at each "
        "stage (reading the real clips, each model, the references).");
  m.def("emotion_names", &data::paper_styles,
        "the paper's labels (normal, angry, happy, sad, tired), those of Bandai-Namco-1's models; a model's own: Model.styles");
  m.def("variants", [] {
    std::vector<std::string> v;
    for (const auto& x : eval::builtin_variants()) v.push_back(x.name);
    return v;
  }, "the built-in variants (emovae sweep's names)");
  m.attr("default_variant") = eval::kDefaultVariant;
}
