// persuade store info STORE: what a recording store holds, after checking it.
#include <iostream>

#include "cli_support.hpp"
#include "commands.hpp"
#include "persuade/core/error.hpp"
#include "persuade/store/store_reader.hpp"

namespace persuade::app {

void register_store_commands(CLI::App& root) {
  auto* group = root.add_subcommand("store", "Inspect a recording store");
  group->require_subcommand(1);

  struct InfoArgs {
    std::string store;
    std::string check = "quick";
    bool json = false;
  };
  auto args = std::make_shared<InfoArgs>();
  auto* info = group->add_subcommand(
      "info", "Check a store (SQLite integrity, schema version) and print what it holds");
  info->add_option("STORE", args->store, "Recording store file")->required();
  info->add_option("--check", args->check,
                   "quick: PRAGMA quick_check; full: PRAGMA integrity_check (also indexes)")
      ->check(CLI::IsMember({"quick", "full"}))
      ->capture_default_str();
  info->add_flag("--json", args->json, "Print one JSON object on stdout");
  info->callback([args] {
    const store::StoreReader reader(args->store, args->check == "full"
                                                     ? store::IntegrityCheck::full
                                                     : store::IntegrityCheck::quick);
    const store::StudyInfo& study = reader.study();
    const store::StoreCounts c = reader.counts();
    if (args->json) {
      print_json({{"store", args->store},
                  {"integrity", "ok"},
                  {"schema_version", store::kSchemaVersion},
                  {"study", study.name},
                  {"protocol_version", study.protocol_version},
                  {"protocol_hash", study.protocol_hash},
                  {"program_version", study.program_version},
                  {"created_unix_s", study.created_unix_s},
                  {"seeds", study.seeds},
                  {"display", study.display.to_string()},
                  {"subjects", c.subjects},
                  {"included_subjects", c.included_subjects},
                  {"sessions", c.sessions},
                  {"trial_attempts", c.trial_attempts},
                  {"complete_trials", c.complete_trials},
                  {"samples", c.samples},
                  {"messages", c.messages},
                  {"calibrations", c.calibrations},
                  {"validations", c.validations}});
      return;
    }
    std::cout << args->store << ": integrity ok (" << args->check << " check), schema version "
              << store::kSchemaVersion << "\n"
              << "study " << study.name << ", protocol version " << study.protocol_version
              << " (sha256 " << study.protocol_hash << "), created by persuade "
              << study.program_version << "\n"
              << c.subjects << " subjects (" << c.included_subjects << " included), " << c.sessions
              << " sessions, " << c.trial_attempts << " trial attempts (" << c.complete_trials
              << " trials complete), " << c.samples << " samples, " << c.messages << " messages, "
              << c.calibrations << " calibrations, " << c.validations << " validations\n";
  });
}

}  // namespace persuade::app
