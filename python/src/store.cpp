// persuade.Store: a recording store opened read-only (docs/store.md).
#include <memory>
#include <optional>
#include <string>

#include "bindings.hpp"
#include "convert.hpp"
#include "persuade/core/error.hpp"
#include "persuade/store/store_reader.hpp"

namespace persuade::python {
namespace {

using store::StoreReader;

store::IntegrityCheck parse_check(const std::string& text) {
  if (text == "none") return store::IntegrityCheck::none;
  if (text == "quick") return store::IntegrityCheck::quick;
  if (text == "full") return store::IntegrityCheck::full;
  throw InputError("check: expected none, quick or full, got '" + text + "'");
}

py::dict study_dict(const store::StudyInfo& s) {
  py::dict d;
  d["name"] = s.name;
  d["protocol_hash"] = s.protocol_hash;
  d["protocol_version"] = s.protocol_version;
  d["program_version"] = s.program_version;
  d["seeds"] = s.seeds;
  d["created_unix_s"] = s.created_unix_s;
  d["display"] = s.display.to_string();
  d["protocol_text"] = s.protocol_text;
  return d;
}

py::dict subject_dict(const store::SubjectRecord& s) {
  py::dict d;
  d["code"] = s.code;
  d["status"] = std::string(store::to_string(s.status));
  d["exclusion_reason"] = s.exclusion_reason;
  d["order_index"] = s.order_index;
  d["fields"] = s.fields;
  d["created_unix_s"] = s.created_unix_s;
  return d;
}

py::dict session_dict(const store::SessionRecord& s) {
  py::dict d;
  d["id"] = s.id;
  d["subject"] = s.subject_code;
  d["number"] = s.number;
  d["tracker_uri"] = s.tracker_uri;
  d["sampling_rate_hz"] = s.sampling_rate_hz;
  d["recorded_eye"] = s.recorded_eye;
  d["started_unix_ms"] = s.started_unix_ms;
  d["ended_unix_ms"] = s.ended_unix_ms;
  return d;
}

py::dict trial_dict(const store::TrialRecord& t) {
  py::dict d;
  d["id"] = t.id;
  d["subject"] = t.subject_code;
  d["session_id"] = t.session_id;
  d["position"] = t.position;
  d["image_set"] = t.image_set;
  d["method"] = std::string(to_string(t.method));
  d["region"] = t.region;
  d["filler"] = t.filler;
  d["image"] = t.image;
  d["stimulus_path"] = t.stimulus_path;
  d["stimulus_sha256"] = t.stimulus_sha256;
  d["roi_mask_path"] = t.roi_mask_path;
  d["roi_mask_sha256"] = t.roi_mask_sha256;
  d["left_px"] = t.placement.x_px;
  d["top_px"] = t.placement.y_px;
  d["width_px"] = t.placement.width_px;
  d["height_px"] = t.placement.height_px;
  d["onset_us"] = t.onset_device_us;
  d["offset_us"] = t.offset_device_us ? py::cast(*t.offset_device_us) : py::none();
  d["attempt"] = t.attempt;
  d["status"] = std::string(store::to_string(t.status));
  d["dropped_frames"] = t.dropped_frames;
  return d;
}

py::dict calibration_dict(const store::CalibrationRecord& c) {
  py::dict d;
  d["id"] = c.id;
  d["session_id"] = c.session_id;
  d["device_time_us"] = c.device_time_us;
  d["model"] = c.model;
  d["map_json"] = c.map_json;
  d["coefficients_x"] = to_array(c.coefficients_x);
  d["coefficients_y"] = to_array(c.coefficients_y);
  d["mean_residual_px"] = c.mean_residual_px;
  d["max_residual_px"] = c.max_residual_px;
  py::list points;
  for (const auto& p : c.points) {
    py::dict q;
    q["target_x_px"] = p.target_x_px;
    q["target_y_px"] = p.target_y_px;
    q["raw_x"] = p.raw_x;
    q["raw_y"] = p.raw_y;
    q["fitted_x_px"] = p.fitted_x_px;
    q["fitted_y_px"] = p.fitted_y_px;
    q["residual_px"] = p.residual_px;
    q["samples_used"] = p.samples_used;
    points.append(q);
  }
  d["points"] = points;
  return d;
}

py::dict validation_dict(const store::ValidationRecord& v) {
  py::dict d;
  d["id"] = v.id;
  d["session_id"] = v.session_id;
  d["calibration_id"] = v.calibration_id ? py::cast(*v.calibration_id) : py::none();
  d["device_time_us"] = v.device_time_us;
  d["threshold_px"] = v.threshold_px;
  d["passed"] = v.passed;
  py::list points;
  for (const auto& p : v.points) {
    py::dict q;
    q["point_index"] = p.point_index;
    q["attempt"] = p.attempt;
    q["target_x_px"] = p.target_x_px;
    q["target_y_px"] = p.target_y_px;
    q["accuracy_px"] = p.accuracy_px;
    q["accuracy_deg"] = p.accuracy_deg;
    q["precision_rms_s2s_px"] = p.precision_rms_s2s_px;
    q["precision_sd_px"] = p.precision_sd_px;
    q["data_loss"] = p.data_loss;
    q["passed"] = p.passed;
    points.append(q);
  }
  d["points"] = points;
  return d;
}

py::dict message_dict(const store::MessageRecord& r) {
  py::dict d;
  d["id"] = r.id;
  d["session_id"] = r.session_id;
  d["trial_id"] = r.trial_id ? py::cast(*r.trial_id) : py::none();
  d["device_time_us"] = r.message.device_time_us;
  d["host_time_us"] = r.message.host_time_us;
  d["text"] = r.message.text;
  return d;
}

// Every stored field of a session's samples, one array per field.
py::dict raw_sample_columns(const std::vector<GazeSample>& samples) {
  const auto n = static_cast<py::ssize_t>(samples.size());
  py::array_t<std::int64_t> index(n), time(n), host(n);
  py::array_t<double> raw_x(n), raw_y(n), x(n), y(n), pupil(n), confidence(n);
  py::array_t<std::uint32_t> flags(n);
  for (py::ssize_t i = 0; i < n; ++i) {
    const GazeSample& s = samples[static_cast<std::size_t>(i)];
    index.mutable_data()[i] = s.index;
    time.mutable_data()[i] = s.device_time_us;
    host.mutable_data()[i] = s.host_time_us;
    raw_x.mutable_data()[i] = s.raw_x;
    raw_y.mutable_data()[i] = s.raw_y;
    x.mutable_data()[i] = s.x_px;
    y.mutable_data()[i] = s.y_px;
    pupil.mutable_data()[i] = s.pupil;
    confidence.mutable_data()[i] = s.confidence;
    flags.mutable_data()[i] = s.flags;
  }
  py::dict d;
  d["time_us"] = time;
  d["x"] = x;
  d["y"] = y;
  d["pupil"] = pupil;
  d["flags"] = flags;
  d["index"] = index;
  d["host_time_us"] = host;
  d["raw_x"] = raw_x;
  d["raw_y"] = raw_y;
  d["confidence"] = confidence;
  return d;
}

store::TrialRecord require_trial(const StoreReader& reader, std::int64_t trial_id) {
  auto trial = reader.trial(trial_id);
  if (!trial) {
    throw InputError(SourceLocation{reader.path().string(), {}, {}},
                     "no trial with id " + std::to_string(trial_id));
  }
  return *trial;
}

void require_session(const StoreReader& reader, std::int64_t session_id) {
  if (!reader.session(session_id)) {
    throw InputError(SourceLocation{reader.path().string(), {}, {}},
                     "no session with id " + std::to_string(session_id));
  }
}

// The reader with a guard against use from two Python threads at once (the
// long calls release the GIL; one SQLite connection must not be shared).
// `busy` is only read and written while the GIL is held.
struct Reader {
  std::unique_ptr<StoreReader> store;
  bool busy = false;
};

class Busy {
 public:
  explicit Busy(Reader& reader) : reader_(reader) {
    if (reader_.busy) {
      throw RunError(reader_.store->path().string() +
                     ": store used from two threads at once (open one Store per thread)");
    }
    reader_.busy = true;
  }
  ~Busy() { reader_.busy = false; }
  Busy(const Busy&) = delete;
  Busy& operator=(const Busy&) = delete;

 private:
  Reader& reader_;
};

}  // namespace

void register_store(py::module_& m) {
  py::class_<Reader>(m, "StoreReader", "A recording store opened read-only (the C++ StoreReader).")
      .def(py::init([](const std::filesystem::path& path, const std::string& check) {
             const auto integrity = parse_check(check);
             auto reader = std::make_unique<Reader>();
             py::gil_scoped_release release;
             reader->store = std::make_unique<StoreReader>(path, integrity);
             return reader;
           }),
           py::arg("path"), py::arg("check") = "quick")
      .def_property_readonly("path",
                             [](Reader& h) {
                               Busy busy(h);
                               const StoreReader& r = *h.store;
                               return r.path().string();
                             })
      .def("study",
           [](Reader& h) {
             Busy busy(h);
             const StoreReader& r = *h.store;
             return study_dict(r.study());
           })
      .def("counts",
           [](Reader& h) {
             Busy busy(h);
             const StoreReader& r = *h.store;
             const store::StoreCounts c = r.counts();
             py::dict d;
             d["subjects"] = c.subjects;
             d["included_subjects"] = c.included_subjects;
             d["sessions"] = c.sessions;
             d["trial_attempts"] = c.trial_attempts;
             d["complete_trials"] = c.complete_trials;
             d["samples"] = c.samples;
             d["messages"] = c.messages;
             d["calibrations"] = c.calibrations;
             d["validations"] = c.validations;
             return d;
           })
      .def("subjects",
           [](Reader& h) {
             Busy busy(h);
             const StoreReader& r = *h.store;
             py::list out;
             for (const auto& s : r.subjects()) out.append(subject_dict(s));
             return out;
           })
      .def(
          "sessions",
          [](Reader& h, const std::string& subject) {
            Busy busy(h);
            const StoreReader& r = *h.store;
            py::list out;
            for (const auto& s : r.sessions(subject)) out.append(session_dict(s));
            return out;
          },
          py::arg("subject") = "")
      .def(
          "trials",
          [](Reader& h, bool all_attempts, bool include_excluded_subjects) {
            Busy busy(h);
            const StoreReader& r = *h.store;
            py::list out;
            const auto trials =
                all_attempts ? r.trial_attempts() : r.complete_trials(include_excluded_subjects);
            for (const auto& t : trials) out.append(trial_dict(t));
            return out;
          },
          py::arg("all_attempts") = false, py::arg("include_excluded_subjects") = false)
      .def("trial",
           [](Reader& h, std::int64_t id) {
             Busy busy(h);
             const StoreReader& r = *h.store;
             return trial_dict(require_trial(r, id));
           })
      .def(
          "messages",
          [](Reader& h, std::int64_t session, std::optional<std::int64_t> trial) {
            Busy busy(h);
            const StoreReader& r = *h.store;
            require_session(r, session);
            py::list out;
            for (const auto& msg : r.messages(session, trial)) out.append(message_dict(msg));
            return out;
          },
          py::arg("session"), py::arg("trial") = py::none())
      .def("calibrations",
           [](Reader& h, std::int64_t session) {
             Busy busy(h);
             const StoreReader& r = *h.store;
             require_session(r, session);
             py::list out;
             for (const auto& c : r.calibrations(session)) out.append(calibration_dict(c));
             return out;
           })
      .def("validations",
           [](Reader& h, std::int64_t session) {
             Busy busy(h);
             const StoreReader& r = *h.store;
             require_session(r, session);
             py::list out;
             for (const auto& v : r.validations(session)) out.append(validation_dict(v));
             return out;
           })
      .def(
          "samples",
          [](Reader& h, std::int64_t session, std::optional<std::int64_t> from_us,
             std::optional<std::int64_t> to_us) {
            Busy busy(h);
            const StoreReader& r = *h.store;
            require_session(r, session);
            std::vector<GazeSample> samples;
            {
              py::gil_scoped_release release;
              samples =
                  r.raw_samples(session, from_us.value_or(INT64_MIN), to_us.value_or(INT64_MAX));
            }
            return raw_sample_columns(samples);
          },
          py::arg("session"), py::arg("from_us") = py::none(), py::arg("to_us") = py::none())
      .def("gaze",
           [](Reader& h, std::int64_t session) {
             Busy busy(h);
             const StoreReader& r = *h.store;
             require_session(r, session);
             GazeTrace trace;
             {
               py::gil_scoped_release release;
               trace = r.samples(session);
             }
             return trace_columns(trace);
           })
      .def("trial_gaze", [](Reader& h, std::int64_t trial_id) {
        Busy busy(h);
        const StoreReader& r = *h.store;
        const store::TrialRecord trial = require_trial(r, trial_id);
        GazeTrace trace;
        {
          py::gil_scoped_release release;
          trace = r.trial_samples(trial);
        }
        return trace_columns(trace);
      });
}

}  // namespace persuade::python
