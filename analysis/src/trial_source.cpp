#include "persuade/analysis/trial_source.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "persuade/analysis/trials_table.hpp"
#include "persuade/core/atomic_output.hpp"
#include "persuade/core/text.hpp"
#include "persuade/store/store_reader.hpp"

namespace persuade::analysis {
namespace fs = std::filesystem;

namespace {

fs::path folder_of(const fs::path& file) {
  return file.has_parent_path() ? file.parent_path() : fs::path(".");
}

// ---------------------------------------------------------------- TRIALS.csv

class TableSource final : public TrialSource {
 public:
  TableSource(const fs::path& csv, const GazeReadOptions& gaze)
      : csv_(csv), table_(read_trials_table(csv)), gaze_(gaze) {}

  const std::vector<AnalysisTrial>& trials() const override { return table_.rows; }
  std::size_t recording_count() const override { return table_.gaze_files.size(); }
  GazeTrace read_recording(std::size_t i) override {
    return read_gaze_file(table_.gaze_files[i], gaze_).trace;
  }
  std::string recording_name(std::size_t i) const override {
    return table_.gaze_files[i].lexically_relative(folder()).generic_string();
  }
  SourceLocation recording_location(std::size_t i) const override {
    return SourceLocation{table_.gaze_files[i].string(), {}, {}};
  }
  SourceLocation locate(const AnalysisTrial& trial, std::string_view column) const override {
    SourceLocation loc = table_.column_location(column);
    loc.line = trial.line;
    return loc;
  }
  SourceLocation column_location(std::string_view column) const override {
    return table_.column_location(column);
  }
  std::string input_name() const override { return csv_.string(); }
  std::vector<std::pair<std::string, fs::path>> input_files() const override {
    std::vector<std::pair<std::string, fs::path>> files{{csv_.filename().string(), csv_}};
    std::set<fs::path> inputs;
    for (const AnalysisTrial& t : table_.rows) inputs.insert({t.stimulus, t.roi_mask});
    inputs.insert(table_.gaze_files.begin(), table_.gaze_files.end());
    for (const fs::path& p : inputs)
      files.emplace_back(p.lexically_relative(folder()).generic_string(), p);
    return files;
  }
  fs::path folder() const override { return folder_of(csv_); }

 private:
  fs::path csv_;
  TrialsTable table_;
  GazeReadOptions gaze_;
};

// ---------------------------------------------------------------- store

void require_hash(const fs::path& file, const std::string& expected, const fs::path& store) {
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    throw InputError(
        SourceLocation{store.string(), {}, {}},
        "stimulus file " + file.string() + " is missing (give the stimulus folder with --stimuli)");
  }
  if (!expected.empty() && sha256_file_hex(file) != expected) {
    throw InputError(
        SourceLocation{store.string(), {}, {}},
        "stimulus file " + file.string() + " differs from the one recorded (SHA-256 mismatch)");
  }
}

// Means over a validation's points; the accuracy maximum.
ValidationQuality summarise_validation(const std::string& subject, int attempt,
                                       const store::ValidationRecord& v) {
  ValidationQuality q;
  q.subject = subject;
  q.attempt = attempt;
  q.session = v.session_id;
  q.points = v.points.size();
  q.passed = v.passed;
  double accuracy = 0, rms = 0, sd = 0, bcea = 0, loss = 0, max_accuracy = 0;
  std::size_t with_bcea = 0;
  for (const auto& p : v.points) {
    accuracy += p.accuracy_deg;
    max_accuracy = std::max(max_accuracy, p.accuracy_deg);
    rms += p.precision_rms_s2s_deg;
    sd += p.precision_sd_deg;
    loss += p.data_loss;
    if (std::isfinite(p.precision_bcea_deg2)) {
      bcea += p.precision_bcea_deg2;
      ++with_bcea;
    }
  }
  if (q.points == 0) return q;
  const auto n = static_cast<double>(q.points);
  q.mean_accuracy_deg = accuracy / n;
  q.max_accuracy_deg = max_accuracy;
  q.rms_s2s_deg = rms / n;
  q.sd_deg = sd / n;
  q.data_loss_percent = 100.0 * loss / n;
  if (with_bcea == q.points) q.bcea_deg2 = bcea / n;
  return q;
}

class StoreSource final : public TrialSource {
 public:
  StoreSource(const fs::path& store, const fs::path& stimuli) : store_(store), reader_(store) {
    std::map<std::int64_t, std::size_t> recording_of;
    std::map<std::string, std::string> stimulus_hashes;
    for (const auto& r : reader_.complete_trials()) {
      if (r.filler || !r.offset_device_us) continue;
      AnalysisTrial t;
      t.subject = r.subject_code;
      t.trial = r.position;
      t.image_set = r.image_set;
      t.method = r.method;
      t.region = r.region;
      t.stimulus = fs::absolute(stimuli / r.stimulus_path);
      t.roi_mask = fs::absolute(stimuli / r.roi_mask_path);
      require_hash(t.stimulus, r.stimulus_sha256, store);
      require_hash(t.roi_mask, r.roi_mask_sha256, store);
      stimulus_hashes[r.stimulus_path] = r.stimulus_sha256;
      t.drawn = r.placement;
      t.interval = {r.onset_device_us, *r.offset_device_us};
      const auto [it, added] = recording_of.emplace(r.session_id, sessions_.size());
      if (added) sessions_.push_back(r.session_id);
      t.recording = it->second;
      trials_.push_back(std::move(t));
    }
    if (trials_.empty()) {
      throw InputError(SourceLocation{store.string(), {}, {}},
                       "the store holds no complete study trial to analyse");
    }
    const auto& study = reader_.study();
    std::ostringstream prov;
    prov << "store " << store.string() << ": study " << study.name << ", protocol version "
         << study.protocol_version << " (sha256 " << study.protocol_hash
         << "), recorded with persuade " << study.program_version;
    for (const auto& [name, seed] : study.seeds) prov << "; seed " << name << " = " << seed;
    prov << "; " << reader_.included_subject_count() << " included subjects";
    for (const auto& [file, hash] : stimulus_hashes) prov << "; " << file << " sha256 " << hash;
    provenance_ = prov.str();
  }

  const std::vector<AnalysisTrial>& trials() const override { return trials_; }
  std::size_t recording_count() const override { return sessions_.size(); }
  GazeTrace read_recording(std::size_t i) override { return reader_.samples(sessions_[i]); }
  std::string recording_name(std::size_t i) const override {
    return store_.filename().string() + " session " + std::to_string(sessions_[i]);
  }
  SourceLocation recording_location(std::size_t) const override { return whole_store(); }
  SourceLocation locate(const AnalysisTrial&, std::string_view) const override {
    return whole_store();
  }
  SourceLocation column_location(std::string_view) const override { return whole_store(); }
  std::string input_name() const override { return store_.string(); }
  std::vector<std::pair<std::string, fs::path>> input_files() const override {
    std::vector<std::pair<std::string, fs::path>> files{{store_.filename().string(), store_}};
    std::set<fs::path> inputs;
    for (const AnalysisTrial& t : trials_) inputs.insert({t.stimulus, t.roi_mask});
    for (const fs::path& p : inputs)
      files.emplace_back(p.lexically_relative(fs::absolute(folder())).generic_string(), p);
    return files;
  }
  fs::path folder() const override { return folder_of(store_); }
  std::string provenance() const override { return provenance_; }
  std::vector<ValidationQuality> validations() const override {
    std::vector<ValidationQuality> out;
    std::set<std::string> done;
    for (const AnalysisTrial& t : trials_) {
      if (!done.insert(t.subject).second) continue;
      int attempt = 0;
      for (const auto& session : reader_.sessions(t.subject)) {
        for (const auto& v : reader_.validations(session.id))
          out.push_back(summarise_validation(t.subject, ++attempt, v));
      }
    }
    return out;
  }
  const store::StoreReader& reader() const { return reader_; }
  std::int64_t session_of(std::size_t recording) const { return sessions_[recording]; }

 private:
  SourceLocation whole_store() const { return SourceLocation{store_.string(), {}, {}}; }

  fs::path store_;
  store::StoreReader reader_;
  std::vector<AnalysisTrial> trials_;
  std::vector<std::int64_t> sessions_;
  std::string provenance_;
};

std::string session_gaze_tsv(const GazeTrace& trace) {
  std::ostringstream os;
  os.precision(10);
  os << "time_us\tx_px\ty_px\tpupil\tvalid\n";
  for (std::size_t i = 0; i < trace.size(); ++i) {
    os << trace.time_us[i] << '\t';
    if (trace.valid[i])
      os << trace.x_px[i] << '\t' << trace.y_px[i];
    else
      os << '\t';
    os << '\t';
    if (std::isfinite(trace.pupil[i])) os << trace.pupil[i];
    os << '\t' << int(trace.valid[i]) << '\n';
  }
  return os.str();
}

}  // namespace

std::unique_ptr<TrialSource> open_trials_table(const fs::path& csv, const GazeReadOptions& gaze) {
  return std::make_unique<TableSource>(csv, gaze);
}

std::unique_ptr<TrialSource> open_store_trials(const fs::path& store, const fs::path& stimuli) {
  return std::make_unique<StoreSource>(store, stimuli);
}

std::size_t export_store_trials(const fs::path& store, const fs::path& stimuli,
                                const fs::path& csv) {
  StoreSource source(store, stimuli);
  std::ostringstream table;
  table.precision(17);
  const auto& columns = trials_table_columns();
  for (std::size_t i = 0; i < columns.size(); ++i) table << (i ? "," : "") << columns[i];
  table << '\n';
  const auto gaze_name = [&](std::size_t recording) {
    return "gaze-session-" + std::to_string(source.session_of(recording)) + ".tsv";
  };
  for (const AnalysisTrial& t : source.trials()) {
    table << text::csv_quote(t.subject) << ',' << t.trial << ',' << text::csv_quote(t.image_set) << ','
          << to_string(t.method) << ',' << text::csv_quote(t.region) << ','
          << text::csv_quote(t.stimulus.string()) << ',' << text::csv_quote(t.roi_mask.string()) << ','
          << gaze_name(t.recording) << ',' << t.drawn.x_px << ',' << t.drawn.y_px << ','
          << t.drawn.width_px << ',' << t.drawn.height_px << ','
          << static_cast<double>(t.interval.onset_us) / 1000.0 << ','
          << static_cast<double>(t.interval.offset_us) / 1000.0 << '\n';
  }
  // Every file is written under a temporary name and renamed only when all
  // of them are ready, so a failure leaves nothing behind.
  const fs::path dir = folder_of(csv);
  std::vector<std::unique_ptr<AtomicOutput>> outputs;
  for (std::size_t r = 0; r < source.recording_count(); ++r) {
    outputs.push_back(std::make_unique<AtomicOutput>(dir / gaze_name(r)));
    outputs.back()->stream() << session_gaze_tsv(source.read_recording(r));
  }
  outputs.push_back(std::make_unique<AtomicOutput>(csv));
  outputs.back()->stream() << table.str();
  for (auto& out : outputs) out->commit();
  return source.trials().size();
}

}  // namespace persuade::analysis
