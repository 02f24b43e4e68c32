#include "persuade/analysis/store_trials.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "persuade/core/atomic_output.hpp"
#include "persuade/core/error.hpp"
#include "persuade/core/store/store_reader.hpp"

namespace persuade::analysis {
namespace fs = std::filesystem;

namespace {

void write_session_gaze(const store::StoreReader& reader, std::int64_t session,
                        const fs::path& file) {
  const GazeTrace trace = reader.samples(session);
  AtomicOutput out(file);
  auto& os = out.stream();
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
  out.commit();
}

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

// CSV cell: quote when needed.
std::string cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

StoreTrialsExport export_store_trials(const fs::path& store, const fs::path& stimuli,
                                      const fs::path& out_dir) {
  const store::StoreReader reader(store);
  StoreTrialsExport result;
  std::ostringstream csv;
  csv.precision(17);
  csv << "subject,trial,image_set,method,region,stimulus,roi_mask,gaze,stimulus_left_px,stimulus_"
         "top_px,"
         "stimulus_width_px,stimulus_height_px,onset_ms,offset_ms\n";
  std::set<std::int64_t> sessions;
  std::map<std::string, std::string> stimulus_hashes;
  for (const auto& t : reader.complete_trials()) {
    if (t.filler || !t.offset_device_us) continue;
    const fs::path image = fs::absolute(stimuli / t.stimulus_path);
    const fs::path mask = fs::absolute(stimuli / t.roi_mask_path);
    require_hash(image, t.stimulus_sha256, store);
    require_hash(mask, t.roi_mask_sha256, store);
    stimulus_hashes[t.stimulus_path] = t.stimulus_sha256;
    const std::string gaze = "gaze-session-" + std::to_string(t.session_id) + ".tsv";
    sessions.insert(t.session_id);
    csv << cell(t.subject_code) << ',' << t.position << ',' << cell(t.image_set) << ','
        << to_string(t.method) << ',' << cell(t.region) << ',' << cell(image.string()) << ','
        << cell(mask.string()) << ',' << gaze << ',' << t.placement.x_px << ',' << t.placement.y_px
        << ',' << t.placement.width_px << ',' << t.placement.height_px << ','
        << t.onset_device_us / 1000.0 << ',' << *t.offset_device_us / 1000.0 << '\n';
    ++result.trials;
  }
  if (result.trials == 0) {
    throw InputError(SourceLocation{store.string(), {}, {}},
                     "the store holds no complete study trial to analyse");
  }
  for (std::int64_t s : sessions)
    write_session_gaze(reader, s, out_dir / ("gaze-session-" + std::to_string(s) + ".tsv"));
  result.sessions = sessions.size();
  result.trials_csv = out_dir / "TRIALS.csv";
  write_file_atomically(result.trials_csv, csv.str());

  const auto& study = reader.study();
  std::ostringstream prov;
  prov << "store " << store.string() << ": study " << study.name << ", protocol version "
       << study.protocol_version << " (sha256 " << study.protocol_hash
       << "), recorded with persuade " << study.program_version;
  for (const auto& [name, seed] : study.seeds) prov << "; seed " << name << " = " << seed;
  prov << "; " << reader.included_subject_count() << " included subjects";
  for (const auto& [file, hash] : stimulus_hashes) prov << "; " << file << " sha256 " << hash;
  result.provenance = prov.str();
  return result;
}

}  // namespace persuade::analysis
