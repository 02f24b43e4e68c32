// Long-format CSV export for R / pandas / JASP: one row per observation,
// "NA" for missing values (read as missing by R, pandas and JASP by default).
#include <algorithm>
#include <map>
#include <set>

#include "export_common.hpp"
#include "persuade/store/export.hpp"
#include "persuade/store/store_reader.hpp"

namespace persuade::store {
namespace fs = std::filesystem;
using detail::append_csv_field;
using detail::append_number;

namespace {

constexpr std::string_view kNA = "NA";

// Appends fields separated by commas; the caller ends the row.
class Row {
 public:
  explicit Row(std::string& out) : out_(out) {}
  Row& text(std::string_view v) {
    sep();
    append_csv_field(out_, v);
    return *this;
  }
  Row& num(double v) {
    sep();
    append_number(out_, v, kNA);
    return *this;
  }
  Row& integer(std::int64_t v) {
    sep();
    append_number(out_, v);
    return *this;
  }
  Row& optional(std::optional<std::int64_t> v) {
    sep();
    if (v) {
      append_number(out_, *v);
    } else {
      out_.append(kNA);
    }
    return *this;
  }
  void end() { out_.push_back('\n'); }

 private:
  void sep() {
    if (!first_) out_.push_back(',');
    first_ = false;
  }
  std::string& out_;
  bool first_ = true;
};

std::string joined(const std::vector<double>& values) {
  std::string out;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out.push_back(';');
    append_number(out, values[i], kNA);
  }
  return out;
}

// Finds the trial attempt a sample time belongs to within one session.
class TrialLookup {
 public:
  explicit TrialLookup(std::vector<const TrialRecord*> trials) : trials_(std::move(trials)) {
    std::sort(trials_.begin(), trials_.end(), [](const TrialRecord* a, const TrialRecord* b) {
      return a->onset_device_us < b->onset_device_us;
    });
  }
  const TrialRecord* find(TimeUs t) const {
    auto it =
        std::upper_bound(trials_.begin(), trials_.end(), t,
                         [](TimeUs v, const TrialRecord* r) { return v < r->onset_device_us; });
    if (it == trials_.begin()) return nullptr;
    const TrialRecord* r = *std::prev(it);
    const TimeUs end = r->offset_device_us.value_or(INT64_MAX);
    return t < end ? r : nullptr;
  }

 private:
  std::vector<const TrialRecord*> trials_;
};

}  // namespace

ExportSummary export_csv(const fs::path& store_path, const fs::path& out_dir, Progress* progress) {
  NullProgress null_progress;
  Progress& report = progress ? *progress : null_progress;
  const StoreReader reader(store_path);
  const auto subjects = reader.subjects();
  const auto sessions = reader.sessions();
  const auto attempts = reader.trial_attempts();
  std::set<std::int64_t> analysed;
  for (const auto& t : reader.complete_trials(true)) analysed.insert(t.id);

  detail::StagingDirectory staging(out_dir);
  ExportSummary summary;
  summary.subjects = static_cast<std::int64_t>(subjects.size());
  auto open = [&](const std::string& name, const std::string& header) {
    auto sink =
        std::make_unique<detail::TextSink>(staging.file(name), false, (out_dir / name).string());
    sink->write(header);
    ++summary.files;
    return sink;
  };

  {
    auto out = open("subjects.csv", "subject,status,exclusion_reason,order_index,created_unix_s\n");
    for (const auto& s : subjects) {
      Row(out->buffer())
          .text(s.code)
          .text(to_string(s.status))
          .text(s.exclusion_reason)
          .integer(s.order_index)
          .integer(s.created_unix_s)
          .end();
    }
    out->close();
  }
  std::map<std::int64_t, const SessionRecord*> session_by_id;
  {
    auto out = open("sessions.csv",
                    "session_id,subject,session,tracker_uri,sampling_rate_hz,recorded_eye,"
                    "started_unix_ms,ended_unix_ms\n");
    for (const auto& s : sessions) {
      session_by_id[s.id] = &s;
      Row(out->buffer())
          .integer(s.id)
          .text(s.subject_code)
          .integer(s.number)
          .text(s.tracker_uri)
          .num(s.sampling_rate_hz)
          .text(s.recorded_eye)
          .integer(s.started_unix_ms)
          .optional(s.ended_unix_ms ? std::optional<std::int64_t>(s.ended_unix_ms) : std::nullopt)
          .end();
    }
    out->close();
  }
  {
    auto out = open("trials.csv",
                    "trial_id,subject,session_id,position,attempt,status,analysed,image_set,"
                    "method,region,filler,image,stimulus_path,stimulus_sha256,roi_mask_path,"
                    "roi_mask_sha256,placement_x_px,placement_y_px,placement_width_px,"
                    "placement_height_px,onset_device_us,offset_device_us,duration_ms,"
                    "dropped_frames\n");
    for (const auto& t : attempts) {
      const double duration_ms =
          t.offset_device_us ? static_cast<double>(*t.offset_device_us - t.onset_device_us) / 1e3
                             : kNaN;
      Row(out->buffer())
          .integer(t.id)
          .text(t.subject_code)
          .integer(t.session_id)
          .integer(t.position)
          .integer(t.attempt)
          .text(to_string(t.status))
          .integer(analysed.count(t.id) ? 1 : 0)
          .text(t.image_set)
          .text(to_string(t.method))
          .text(t.region)
          .integer(t.filler ? 1 : 0)
          .text(t.image)
          .text(t.stimulus_path)
          .text(t.stimulus_sha256)
          .text(t.roi_mask_path)
          .text(t.roi_mask_sha256)
          .num(t.placement.x_px)
          .num(t.placement.y_px)
          .num(t.placement.width_px)
          .num(t.placement.height_px)
          .integer(t.onset_device_us)
          .optional(t.offset_device_us)
          .num(duration_ms)
          .integer(t.dropped_frames)
          .end();
      ++summary.trials;
    }
    out->close();
  }

  auto samples = open("samples.csv",
                      "subject,session_id,trial_id,position,index,device_time_us,host_time_us,"
                      "raw_x,raw_y,x_px,y_px,pupil,valid,flags,confidence\n");
  auto messages =
      open("messages.csv", "subject,session_id,trial_id,device_time_us,host_time_us,text\n");
  auto calibration =
      open("calibration.csv",
           "subject,session_id,calibration_id,device_time_us,model,point_index,target_x_px,"
           "target_y_px,raw_x,raw_y,fitted_x_px,fitted_y_px,residual_px,samples_used,"
           "mean_residual_px,max_residual_px,coefficients_x,coefficients_y,map_json\n");
  auto validation =
      open("validation.csv",
           "subject,session_id,validation_id,calibration_id,device_time_us,threshold_px,"
           "validation_passed,point_index,attempt,target_x_px,target_y_px,accuracy_px,accuracy_deg,"
           "precision_rms_s2s_px,precision_rms_s2s_deg,precision_sd_px,precision_sd_deg,data_loss,"
           "point_passed,precision_bcea_px2,precision_bcea_deg2\n");

  report.stage("export csv", static_cast<std::int64_t>(sessions.size()));
  std::int64_t sessions_done = 0;
  for (const auto& session : sessions) {
    std::vector<const TrialRecord*> in_session;
    for (const auto& t : attempts) {
      if (t.session_id == session.id) in_session.push_back(&t);
    }
    const TrialLookup lookup(std::move(in_session));
    reader.for_each_sample(session.id, INT64_MIN, INT64_MAX, [&](const GazeSample& s) {
      const TrialRecord* t = lookup.find(s.device_time_us);
      Row(samples->buffer())
          .text(session.subject_code)
          .integer(session.id)
          .optional(t ? std::optional<std::int64_t>(t->id) : std::nullopt)
          .optional(t ? std::optional<std::int64_t>(t->position) : std::nullopt)
          .integer(s.index)
          .integer(s.device_time_us)
          .integer(s.host_time_us)
          .num(s.raw_x)
          .num(s.raw_y)
          .num(s.x_px)
          .num(s.y_px)
          .num(s.pupil)
          .integer(s.valid() ? 1 : 0)
          .integer(s.flags)
          .num(s.confidence)
          .end();
      samples->maybe_flush();
      ++summary.samples;
    });
    for (const auto& m : reader.messages(session.id)) {
      Row(messages->buffer())
          .text(session.subject_code)
          .integer(session.id)
          .optional(m.trial_id)
          .integer(m.message.device_time_us)
          .integer(m.message.host_time_us)
          .text(m.message.text)
          .end();
      messages->maybe_flush();
      ++summary.messages;
    }
    for (const auto& c : reader.calibrations(session.id)) {
      for (std::size_t i = 0; i < c.points.size(); ++i) {
        const auto& p = c.points[i];
        Row(calibration->buffer())
            .text(session.subject_code)
            .integer(session.id)
            .integer(c.id)
            .integer(c.device_time_us)
            .text(c.model)
            .integer(static_cast<std::int64_t>(i))
            .num(p.target_x_px)
            .num(p.target_y_px)
            .num(p.raw_x)
            .num(p.raw_y)
            .num(p.fitted_x_px)
            .num(p.fitted_y_px)
            .num(p.residual_px)
            .integer(p.samples_used)
            .num(c.mean_residual_px)
            .num(c.max_residual_px)
            .text(joined(c.coefficients_x))
            .text(joined(c.coefficients_y))
            .text(c.map_json)
            .end();
      }
    }
    for (const auto& v : reader.validations(session.id)) {
      for (const auto& p : v.points) {
        Row(validation->buffer())
            .text(session.subject_code)
            .integer(session.id)
            .integer(v.id)
            .optional(v.calibration_id)
            .integer(v.device_time_us)
            .num(v.threshold_px)
            .integer(v.passed ? 1 : 0)
            .integer(p.point_index)
            .integer(p.attempt)
            .num(p.target_x_px)
            .num(p.target_y_px)
            .num(p.accuracy_px)
            .num(p.accuracy_deg)
            .num(p.precision_rms_s2s_px)
            .num(p.precision_rms_s2s_deg)
            .num(p.precision_sd_px)
            .num(p.precision_sd_deg)
            .num(p.data_loss)
            .integer(p.passed ? 1 : 0)
            .num(p.precision_bcea_px2)
            .num(p.precision_bcea_deg2)
            .end();
      }
    }
    report.advance(++sessions_done);
  }
  samples->close();
  messages->close();
  calibration->close();
  validation->close();
  staging.commit();
  return summary;
}

}  // namespace persuade::store
