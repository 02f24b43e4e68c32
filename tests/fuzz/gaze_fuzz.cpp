// Fuzz targets: the gaze readers of analysis/gaze_io.hpp, exactly as
// `persuade fixations` calls them (parse_gaze_text is what read_gaze_file
// runs on the mapped file). Built three times, PERSUADE_FUZZ_GAZE_FORMAT
// selecting TSV, CSV or EyeLink ASC.
//
// Variants chosen by the input's length, so seeds stay plain text: CSV
// inputs of odd length are read with a --columns mapping, ASC inputs with
// --eye auto/left/right/average by length modulo 4.
// Invariants (docs/gaze-input.md): the columns have one entry per sample,
// time strictly increasing, valid is 0 or 1, invalid samples have NaN x and
// y, valid samples finite x and y; the interval estimate, when there is
// one, is positive and finite. There is no public gaze writer, so no round
// trip.
#include <cmath>

#include "fuzz_support.hpp"
#include "persuade/analysis/gaze_io.hpp"

using namespace persuade;
using namespace persuade::analysis;

#ifndef PERSUADE_FUZZ_GAZE_FORMAT
#error "define PERSUADE_FUZZ_GAZE_FORMAT as tsv, csv or asc"
#endif
#define PERSUADE_STRINGIFY2(x) #x
#define PERSUADE_STRINGIFY(x) PERSUADE_STRINGIFY2(x)

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const GazeFormat format = GazeFormat::PERSUADE_FUZZ_GAZE_FORMAT;
  const std::string file_name = "fuzz." PERSUADE_STRINGIFY(PERSUADE_FUZZ_GAZE_FORMAT);
  GazeReadOptions options;
  options.format = format;
  if (format == GazeFormat::csv && size % 2 == 1)
    options.columns =
        ColumnMapping::parse("time=TimeStamp:us,x=GazePointX,y=GazePointY,valid=Validity");
  if (format == GazeFormat::asc) options.eye = static_cast<AscEye>(size % 4);

  GazeRecording recording;
  try {
    recording = parse_gaze_text(fuzz::as_text(data, size), file_name, options);
  } catch (const Error& e) {
    fuzz::check_error_names_source(e, file_name);
    return 0;
  }
  const GazeTrace& t = recording.trace;
  PERSUADE_FUZZ_CHECK(recording.format == format);
  PERSUADE_FUZZ_CHECK(t.x_px.size() == t.size() && t.y_px.size() == t.size());
  PERSUADE_FUZZ_CHECK(t.pupil.size() == t.size() && t.valid.size() == t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (i > 0) PERSUADE_FUZZ_CHECK(t.time_us[i] > t.time_us[i - 1]);
    PERSUADE_FUZZ_CHECK(t.valid[i] == 0 || t.valid[i] == 1);
    if (t.valid[i] == 0) {
      PERSUADE_FUZZ_CHECK(std::isnan(t.x_px[i]) && std::isnan(t.y_px[i]));
    } else {
      PERSUADE_FUZZ_CHECK(std::isfinite(t.x_px[i]) && std::isfinite(t.y_px[i]));
    }
  }
  if (format == GazeFormat::asc) {
    PERSUADE_FUZZ_CHECK(recording.eye == "left" || recording.eye == "right" ||
                        recording.eye == "average" || recording.eye == "monocular");
  }
  try {
    const double interval_us = estimate_sample_interval_us(t, file_name);
    PERSUADE_FUZZ_CHECK(std::isfinite(interval_us) && interval_us > 0);
  } catch (const Error& e) {
    fuzz::check_error_names_source(e, file_name);
  }
  return 0;
}
