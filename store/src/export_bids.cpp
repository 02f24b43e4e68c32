// BIDS >= 1.11 eye-tracking export (BEP020): one run per complete trial.
#include <algorithm>
#include <cctype>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "export_common.hpp"
#include "persuade/core/atomic_output.hpp"
#include "persuade/core/error.hpp"
#include "persuade/store/export.hpp"
#include "persuade/store/store_reader.hpp"
#include "sqlite.hpp"

namespace persuade::store {
namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

constexpr const char* kBidsVersion = "1.11.0";

// BIDS labels are alphanumeric: drop everything else from the pseudonym.
std::string bids_label(const std::string& code) {
  std::string label;
  for (char c : code) {
    if (std::isalnum(static_cast<unsigned char>(c))) label.push_back(c);
  }
  return label;
}

std::map<std::string, std::string> subject_labels(const fs::path& store,
                                                  const std::vector<SubjectRecord>& subjects) {
  std::map<std::string, std::string> labels;
  std::map<std::string, std::string> owner;
  for (const SubjectRecord& s : subjects) {
    const std::string label = bids_label(s.code);
    if (label.empty()) {
      detail::throw_input(store,
                          "subject '" + s.code + "' has no letters or digits for a BIDS label");
    }
    if (auto it = owner.find(label); it != owner.end()) {
      detail::throw_input(store, "subjects '" + it->second + "' and '" + s.code +
                                     "' both become BIDS label 'sub-" + label + "'");
    }
    owner[label] = s.code;
    labels[s.code] = label;
  }
  return labels;
}

ordered_json screen_fields(const DisplayGeometry& d) {
  ordered_json j;
  j["ScreenDistance"] = d.distance_mm / 1000.0;
  j["ScreenOrigin"] = {"top", "left"};
  j["ScreenRefreshRate"] = d.refresh_hz;
  j["ScreenResolution"] = {d.width_px, d.height_px};
  j["ScreenSize"] = {d.width_mm / 1000.0, d.height_mm / 1000.0};
  return j;
}

// Calibration metadata of a trial: the last calibration and the last
// validation before the stimulus onset in the trial's session.
void add_calibration_fields(ordered_json& j, const std::vector<CalibrationRecord>& calibrations,
                            const std::vector<ValidationRecord>& validations, TimeUs onset_us) {
  const CalibrationRecord* calibration = nullptr;
  std::int64_t count = 0;
  for (const auto& c : calibrations) {
    if (c.device_time_us <= onset_us) {
      calibration = &c;
      ++count;
    }
  }
  const ValidationRecord* validation = nullptr;
  for (const auto& v : validations) {
    if (v.device_time_us <= onset_us) validation = &v;
  }
  j["CalibrationCount"] = count;
  if (calibration) {
    j["CalibrationType"] = "HV" + std::to_string(calibration->points.size());
    ordered_json positions = ordered_json::array();
    for (const auto& p : calibration->points) positions.push_back({p.target_x_px, p.target_y_px});
    j["CalibrationPosition"] = positions;
  }
  if (validation && !validation->points.empty()) {
    // The last attempt of every point is the one the acceptance rule used.
    std::map<int, const ValidationPoint*> last;
    for (const auto& p : validation->points) last[p.point_index] = &p;
    double sum = 0, max = 0;
    std::int64_t n = 0;
    for (const auto& [index, p] : last) {
      if (std::isnan(p->accuracy_deg)) continue;
      sum += p->accuracy_deg;
      max = std::max(max, p->accuracy_deg);
      ++n;
    }
    if (n > 0) {
      j["AverageCalibrationError"] = sum / static_cast<double>(n);
      j["MaximalCalibrationError"] = max;
      j["CalibrationUnit"] = "deg";
    }
  }
}

constexpr const char* kTaskDescription =
    "Free viewing of rendered 3-D models for 5 s each (Kim & Varshney 2008, section 6.2)";

// The device, from the tracker URI's scheme and the "tracker_info ...
// model=NAME" message a network tracker's driver records at its handshake.
void add_device_fields(ordered_json& j, const SessionRecord& session,
                       const std::vector<MessageRecord>& messages) {
  const std::string& uri = session.tracker_uri;
  if (uri.rfind("iscan:", 0) == 0) {
    j["Manufacturer"] = "ISCAN";
    return;
  }
  if (uri.rfind("pupil:", 0) == 0) {
    j["Manufacturer"] = "Pupil Labs";
    j["ManufacturersModelName"] = "Pupil Core";
    return;
  }
  if (uri.rfind("gazepoint:", 0) != 0) return;
  j["Manufacturer"] = "Gazepoint";
  for (const MessageRecord& m : messages) {
    const std::string& t = m.message.text;
    if (t.rfind("tracker_info ", 0) != 0) continue;
    const auto at = t.find(" model=");
    if (at == std::string::npos) continue;
    const auto from = at + 7;
    const std::string model = t.substr(from, t.find(' ', from) - from);
    if (!model.empty() && model != "?") j["ManufacturersModelName"] = model;
    return;
  }
}

// Pupil Core gives each gaze a confidence (the only tracker here that does):
// its sessions' physio files carry it as a fifth column.
bool session_has_confidence(const SessionRecord& session) {
  return session.tracker_uri.rfind("pupil:", 0) == 0;
}

ordered_json physio_sidecar(const StudyInfo& study, const std::string& task,
                            const SessionRecord& session,
                            const std::vector<CalibrationRecord>& calibrations,
                            const std::vector<ValidationRecord>& validations,
                            const std::vector<MessageRecord>& messages, const TrialRecord& trial,
                            TimeUs first_sample_us) {
  ordered_json j;
  j["TaskName"] = task;
  j["TaskDescription"] = kTaskDescription;
  j["PhysioType"] = "eyetrack";
  j["SamplingFrequency"] = session.sampling_rate_hz;
  j["StartTime"] = static_cast<double>(first_sample_us - trial.onset_device_us) / 1e6;
  j["Columns"] = {"timestamp", "x_coordinate", "y_coordinate", "pupil_size"};
  j["timestamp"] = {{"Description",
                     "Device time of the sample (tracker timeline: record index "
                     "times the nominal period)"},
                    {"Units", "us"}};
  j["x_coordinate"] = {{"LongName", "Gaze position (x)"},
                       {"Description", "Calibrated gaze position on the screen, x to the right"},
                       {"Units", "pixel"}};
  j["y_coordinate"] = {{"LongName", "Gaze position (y)"},
                       {"Description", "Calibrated gaze position on the screen, y downwards"},
                       {"Units", "pixel"}};
  j["pupil_size"] = {{"Description", "Pupil size as reported by the eye tracker"},
                     {"Units", "a.u."}};
  if (session_has_confidence(session)) {
    j["Columns"].push_back("confidence");
    j["confidence"] = {
        {"Description",
         "The tracker's confidence in the gaze sample, 0 to 1 (Pupil Core); below the "
         "driver's threshold (the tracker URI's confidence parameter) the sample is track "
         "loss and its coordinates are n/a"},
        {"Units", "arbitrary"}};
  }
  j["RecordedEye"] = session.recorded_eye;
  j["SampleCoordinateSystem"] = "gaze-on-screen";
  j["SampleCoordinateUnits"] = "pixel";
  j["EnvironmentCoordinates"] = "top-left";
  add_device_fields(j, session, messages);
  j["SoftwareVersions"] = "persuade " + study.program_version;
  j["TrackerURI"] = session.tracker_uri;
  add_calibration_fields(j, calibrations, validations, trial.onset_device_us);
  j.update(screen_fields(study.display));
  return j;
}

ordered_json physioevents_sidecar() {
  ordered_json j;
  j["Columns"] = {"onset", "duration", "trial_type", "blink", "message"};
  j["Description"] = "Messages logged by persuade during the trial (stimulus onset, clicks, ...)";
  j["ForeignIndexColumn"] = "timestamp";
  j["onset"] = {{"Description", "Device time of the message"}, {"Units", "us"}};
  j["duration"] = {{"Description", "Not used for messages"}, {"Units", "us"}};
  j["trial_type"] = {{"Description", "Not used for messages"}};
  j["blink"] = {{"Description", "Not used for messages"}};
  j["message"] = {{"Description", "Message text"}};
  return j;
}

ordered_json events_sidecar(const StudyInfo& study) {
  // Only column descriptions and StimulusPresentation belong here (the
  // validator rejects TaskName at the top level of an events sidecar); the
  // task is named in each physio sidecar.
  ordered_json j;
  j["StimulusPresentation"] = screen_fields(study.display);
  j["onset"] = {{"Description", "Stimulus onset, seconds from the start of the run"},
                {"Units", "s"}};
  j["duration"] = {{"Description", "Time the stimulus was shown"}, {"Units", "s"}};
  j["trial_type"] = {{"Description", "Stimulus condition"},
                     {"Levels",
                      {{"original", "unfiltered model"},
                       {"gaussian", "Gaussian-filtered region"},
                       {"persuasion", "persuasion-filtered region"},
                       {"filler", "filler image, not analysed"}}}};
  j["stim_file"] = {{"Description", "Stimulus image, as recorded by the session runner"}};
  j["stim_sha256"] = {{"Description", "SHA-256 of the stimulus image"}};
  j["image_set"] = {{"Description", "Image set of the protocol"}};
  j["region"] = {{"Description", "Region the trial is analysed against (n/a for fillers)"}};
  j["roi_mask"] = {{"Description", "ROI mask image of that region"}};
  j["placement"] = {{"Description", "Stimulus rectangle on screen: x,y,width,height"},
                    {"Units", "pixel"}};
  j["attempt"] = {{"Description", "Attempt number of this trial (re-runs after a crash)"}};
  j["dropped_frames"] = {{"Description", "Frames dropped by the presenter during the trial"}};
  return j;
}

std::string events_tsv(const TrialRecord& t) {
  using detail::append_number;
  using detail::append_tsv_text;
  std::string out =
      "onset\tduration\ttrial_type\tstim_file\tstim_sha256\timage_set\tregion\troi_mask\t"
      "placement\tattempt\tdropped_frames\n";
  out += "0\t";
  append_number(out, static_cast<double>(*t.offset_device_us - t.onset_device_us) / 1e6, "n/a");
  out += '\t';
  append_tsv_text(out, t.filler ? "filler" : std::string(to_string(t.method)));
  out += '\t';
  append_tsv_text(out, t.stimulus_path);
  out += '\t';
  append_tsv_text(out, t.stimulus_sha256);
  out += '\t';
  append_tsv_text(out, t.image_set);
  out += '\t';
  append_tsv_text(out, t.region);
  out += '\t';
  append_tsv_text(out, t.roi_mask_path);
  out += '\t';
  const double rect[] = {t.placement.x_px, t.placement.y_px, t.placement.width_px,
                         t.placement.height_px};
  for (std::size_t i = 0; i < 4; ++i) {
    append_number(out, rect[i], "n/a");
    out += i < 3 ? ',' : '\t';
  }
  append_number(out, static_cast<std::int64_t>(t.attempt));
  out += '\t';
  append_number(out, t.dropped_frames);
  out += '\n';
  return out;
}

// A stimulus or mask file into the dataset, after checking it is the one
// the store recorded (a different file would misdescribe the recording).
void copy_stimulus(const fs::path& from, const std::string& sha256, const fs::path& to) {
  if (!fs::is_regular_file(from))
    throw InputError(SourceLocation{from.string(), {}, {}}, "stimulus file not found (--stimuli)");
  if (!sha256.empty() && sha256_file_hex(from) != sha256)
    throw InputError(SourceLocation{from.string(), {}, {}},
                     "stimulus file differs from the one the store recorded (SHA-256)");
  std::error_code ec;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (ec) throw RunError(SourceLocation{to.string(), {}, {}}, "cannot copy stimulus (" + ec.message() + ")");
}

std::string dataset_description(const StudyInfo& study, const std::vector<std::string>& authors) {
  ordered_json j;
  j["Name"] = study.name.empty() ? "persuade study" : study.name;
  j["BIDSVersion"] = kBidsVersion;
  j["DatasetType"] = "raw";
  if (!authors.empty()) j["Authors"] = authors;
  j["GeneratedBy"] = ordered_json::array(
      {{{"Name", "persuade"},
        {"Version", study.program_version},
        {"Description", "Exported from a persuade recording store; protocol version " +
                            study.protocol_version + ", protocol sha256 " + study.protocol_hash}}});
  return j.dump(2) + "\n";
}

std::string participants_tsv(const std::vector<SubjectRecord>& subjects,
                             const std::map<std::string, std::string>& labels,
                             const std::vector<std::string>& field_names) {
  std::string out = "participant_id\tpersuade_code\tstatus\texclusion_reason\torder_index";
  for (const auto& name : field_names) out += "\t" + name;
  out += '\n';
  for (const SubjectRecord& s : subjects) {
    out +=
        "sub-" + labels.at(s.code) + "\t" + s.code + "\t" + std::string(to_string(s.status)) + "\t";
    detail::append_tsv_text(out, s.exclusion_reason);
    out += "\t";
    detail::append_number(out, s.order_index);
    for (const auto& name : field_names) {
      out += '\t';
      const auto it = s.fields.find(name);
      detail::append_tsv_text(out, it == s.fields.end() ? std::string() : it->second);
    }
    out += '\n';
  }
  return out;
}

std::string participants_json(const std::vector<std::string>& field_names) {
  ordered_json j;
  j["participant_id"] = {{"Description", "BIDS label: the pseudonym without other characters"}};
  j["persuade_code"] = {{"Description", "Pseudonymous subject code in the recording store"}};
  j["status"] = {
      {"Description", "Whether the subject counts in the study"},
      {"Levels", {{"included", "passed validation"}, {"excluded", "excluded, see reason"}}}};
  j["exclusion_reason"] = {{"Description", "Why the subject was excluded"}};
  j["order_index"] = {{"Description", "Index of the counterbalanced trial order assigned"}};
  for (const auto& name : field_names) {
    j[name] = {{"Description", "Subject field declared by the protocol"}};
  }
  return j.dump(2) + "\n";
}

struct SessionData {
  SessionRecord session;
  std::vector<CalibrationRecord> calibrations;
  std::vector<ValidationRecord> validations;
  std::vector<MessageRecord> messages;
};

}  // namespace

ExportSummary export_bids(const fs::path& store_path, const fs::path& out_dir,
                          const BidsExportOptions& options, Progress* progress) {
  NullProgress null_progress;
  Progress& report = progress ? *progress : null_progress;
  const StoreReader reader(store_path);
  const StudyInfo& study = reader.study();
  if (bids_label(options.task_label) != options.task_label || options.task_label.empty()) {
    throw InputError("task label '" + options.task_label + "' must be letters and digits only");
  }

  std::vector<SubjectRecord> subjects;
  for (auto& s : reader.subjects()) {
    if (options.include_excluded_subjects || s.status == SubjectStatus::included) {
      subjects.push_back(std::move(s));
    }
  }
  const auto labels = subject_labels(store_path, subjects);
  std::set<std::string> field_set;
  for (const auto& s : subjects) {
    for (const auto& [name, value] : s.fields) field_set.insert(name);
  }
  const std::vector<std::string> field_names(field_set.begin(), field_set.end());
  const auto trials = reader.complete_trials(options.include_excluded_subjects);

  detail::StagingDirectory staging(out_dir);
  ExportSummary summary;
  auto write_small = [&](const fs::path& relative, const std::string& contents) {
    detail::write_text_file(staging.file(relative), contents, (out_dir / relative).string());
    ++summary.files;
  };
  write_small("dataset_description.json", dataset_description(study, options.authors));
  write_small("participants.tsv", participants_tsv(subjects, labels, field_names));
  write_small("participants.json", participants_json(field_names));
  write_small("README.md",
              "# " + (study.name.empty() ? std::string("persuade study") : study.name) +
                  "\n\nEye-tracking recordings exported by persuade " + study.program_version +
                  " from a recording store.\nOne run per trial (run index = position in the "
                  "subject's trial order);\nsamples from stimulus onset to offset, device time "
                  "in microseconds.\n");
  write_small("task-" + options.task_label + "_events.json",
              events_sidecar(study).dump(2) + "\n");
  summary.subjects = static_cast<std::int64_t>(subjects.size());

  std::map<std::int64_t, SessionData> sessions;
  std::set<std::string> stimuli;  // copied into stimuli/ already
  std::set<std::string> masks;    // of those, the ROI masks
  report.stage("export bids", static_cast<std::int64_t>(trials.size()));
  for (const TrialRecord& trial : trials) {
    const auto label_it = labels.find(trial.subject_code);
    if (label_it == labels.end()) continue;  // subject filtered out
    auto [it, inserted] = sessions.try_emplace(trial.session_id);
    SessionData& data = it->second;
    if (inserted) {
      data.session = reader.session(trial.session_id).value();
      data.calibrations = reader.calibrations(trial.session_id);
      data.validations = reader.validations(trial.session_id);
      data.messages = reader.messages(trial.session_id);
    }
    const std::string stem = "sub-" + label_it->second + "_ses-" +
                             std::to_string(data.session.number) + "_task-" + options.task_label +
                             "_run-" + std::to_string(trial.position);
    const fs::path folder = fs::path("sub-" + label_it->second) /
                            ("ses-" + std::to_string(data.session.number)) / "beh";
    const TimeUs offset = trial.offset_device_us.value_or(trial.onset_device_us);

    const fs::path physio_name = folder / (stem + "_recording-eye1_physio.tsv.gz");
    detail::TextSink physio(staging.file(physio_name), true, (out_dir / physio_name).string());
    TimeUs first_sample_us = trial.onset_device_us;
    bool first = true;
    const bool with_confidence = session_has_confidence(data.session);
    reader.for_each_sample(trial.session_id, trial.onset_device_us, offset,
                           [&](const GazeSample& s) {
                             if (first) first_sample_us = s.device_time_us;
                             first = false;
                             std::string& line = physio.buffer();
                             detail::append_number(line, s.device_time_us);
                             line += '\t';
                             detail::append_number(line, s.valid() ? s.x_px : kNaN, "n/a");
                             line += '\t';
                             detail::append_number(line, s.valid() ? s.y_px : kNaN, "n/a");
                             line += '\t';
                             detail::append_number(line, s.pupil, "n/a");
                             if (with_confidence) {
                               line += '\t';
                               detail::append_number(line, s.confidence, "n/a");
                             }
                             line += '\n';
                             physio.maybe_flush();
                             ++summary.samples;
                           });
    physio.close();
    write_small(folder / (stem + "_recording-eye1_physio.json"),
                physio_sidecar(study, options.task_label, data.session, data.calibrations,
                               data.validations, data.messages, trial, first_sample_us)
                        .dump(2) +
                    "\n");

    const fs::path events_name = folder / (stem + "_recording-eye1_physioevents.tsv.gz");
    detail::TextSink events(staging.file(events_name), true, (out_dir / events_name).string());
    for (const MessageRecord& m : data.messages) {
      const bool in_trial = m.trial_id ? *m.trial_id == trial.id
                                       : m.message.device_time_us >= trial.onset_device_us &&
                                             m.message.device_time_us < offset;
      if (!in_trial) continue;
      std::string& line = events.buffer();
      detail::append_number(line, m.message.device_time_us);
      line += "\tn/a\tn/a\tn/a\t";
      detail::append_tsv_text(line, m.message.text);
      line += '\n';
      ++summary.messages;
    }
    events.close();
    ++summary.files;
    write_small(folder / (stem + "_recording-eye1_physioevents.json"),
                physioevents_sidecar().dump(2) + "\n");
    write_small(folder / (stem + "_events.tsv"), events_tsv(trial));
    if (!options.stimuli_dir.empty()) {
      for (const auto& [file, sha256] : {std::pair{trial.stimulus_path, trial.stimulus_sha256},
                                         std::pair{trial.roi_mask_path, trial.roi_mask_sha256}}) {
        if (!file.empty() && stimuli.insert(file).second) {
          copy_stimulus(options.stimuli_dir / file, sha256, staging.file(fs::path("stimuli") / file));
          ++summary.files;
        }
      }
      // Masks are referenced by the roi_mask column, which BIDS does not
      // know: listed in .bidsignore, or the validator calls them unused.
      if (!trial.roi_mask_path.empty()) masks.insert("stimuli/" + trial.roi_mask_path);
    }
    ++summary.files;  // the physio.tsv.gz
    ++summary.trials;
    report.advance(summary.trials);
  }
  if (!masks.empty()) {
    std::string ignore;
    for (const std::string& m : masks) ignore += m + "\n";
    write_small(".bidsignore", ignore);
  }
  staging.commit();
  return summary;
}

}  // namespace persuade::store
