// Fuzz target: the study protocol reader (protocols/protocol.hpp), the
// TOML -> Protocol step of `persuade protocol check`, `persuade stimuli` and
// `persuade run` (load_protocol reads the file and calls parse_protocol).
//
// Invariants: a protocol read lists its images (protocol_images) with
// unique keys, and every image set it has can be found by name. There is
// no protocol writer, so no round trip.
#include <set>

#include "fuzz_support.hpp"
#include "persuade/protocols/protocol.hpp"

using namespace persuade;
using namespace persuade::protocols;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string file_name = "fuzz.toml";
  Protocol protocol;
  try {
    protocol = parse_protocol(fuzz::as_text(data, size), file_name);
  } catch (const Error& e) {
    fuzz::check_error_names_source(e, file_name);
    return 0;
  }
  PERSUADE_FUZZ_CHECK(protocol.sha256.size() == 64);
  for (const ImageSet& set : protocol.image_sets)
    PERSUADE_FUZZ_CHECK(protocol.find_set(set.name) != nullptr);
  std::set<std::string> keys;
  for (const ImageId& image : protocol_images(protocol))
    PERSUADE_FUZZ_CHECK(keys.insert(image.key()).second);
  return 0;
}
