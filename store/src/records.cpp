#include "persuade/store/records.hpp"

#include "persuade/core/error.hpp"

namespace persuade::store {

std::string_view to_string(SubjectStatus s) {
  return s == SubjectStatus::included ? "included" : "excluded";
}

SubjectStatus parse_subject_status(std::string_view text) {
  if (text == "included") return SubjectStatus::included;
  if (text == "excluded") return SubjectStatus::excluded;
  throw InputError("subject status must be included or excluded, got '" + std::string(text) + "'");
}

std::string_view to_string(TrialStatus s) {
  switch (s) {
    case TrialStatus::incomplete:
      return "incomplete";
    case TrialStatus::complete:
      return "complete";
    case TrialStatus::excluded:
      return "excluded";
  }
  return "incomplete";
}

TrialStatus parse_trial_status(std::string_view text) {
  if (text == "incomplete") return TrialStatus::incomplete;
  if (text == "complete") return TrialStatus::complete;
  if (text == "excluded") return TrialStatus::excluded;
  throw InputError("trial status must be incomplete, complete or excluded, got '" +
                   std::string(text) + "'");
}

}  // namespace persuade::store
