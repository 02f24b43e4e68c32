#pragma once
// The TSV recording written by `persuade tracker record` and read by
// `replay:`. Layout (tab-separated, '#' lines are comments):
//
//   # persuade tracker recording v1
//   # uri<TAB>iscan:/dev/pts/3?rate=60
//   # rate_hz<TAB>60
//   # words<TAB>x,y,pupil
//   # signed<TAB>none
//   # calibration<TAB>{...json...}          (when a calibration was applied)
//   index device_time_us host_time_us w0 .. w<N-1> raw_x raw_y pupil x_px y_px flags
//   ...one row per record...
//   # message<TAB>device_time_us<TAB>host_time_us<TAB>text
//
// w<i> are the raw 16-bit record words; raw_x/raw_y/pupil are device values
// (word / 10); x_px/y_px are screen pixels after calibration ("nan" when
// none); flags are the SampleFlags / TrackerSampleFlags bits as an integer.
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "persuade/core/gaze.hpp"
#include "persuade/tracker/tracker.hpp"

namespace persuade::tracker {

struct RecordingHeader {
  std::string uri;
  double rate_hz = 60;
  IscanFormat format;
  std::string calibration_json;  ///< empty when no calibration was applied
};

/// Streams rows into `out` (the caller owns the stream, e.g. an AtomicOutput).
/// Not thread-safe.
class TsvRecordingWriter {
 public:
  TsvRecordingWriter(std::ostream& out, const RecordingHeader& header);
  void write(const TrackerSample& sample);
  void write(const Message& message);

 private:
  std::ostream& out_;
  std::size_t word_count_;
  std::string line_;
};

struct TsvRecording {
  RecordingHeader header;
  std::vector<TrackerSample> samples;
  std::vector<Message> messages;
};

/// Reads a recording. Throws InputError "<file>:<line>:<column>: ...".
TsvRecording read_tsv_recording(const std::filesystem::path& file);

}  // namespace persuade::tracker
