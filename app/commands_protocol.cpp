// persuade protocol order: counterbalanced trial orders for a study.
#include <iostream>

#include "cli_support.hpp"
#include "commands.hpp"
#include "persuade/protocols/orders.hpp"
#include "persuade/protocols/protocol.hpp"

namespace persuade::app {
namespace {

nlohmann::json orders_json(const protocols::OrderPlan& plan) {
  nlohmann::json subjects = nlohmann::json::array();
  for (const auto& s : plan.subjects) {
    nlohmann::json trials = nlohmann::json::array();
    for (const auto& t : s.trials) {
      trials.push_back({{"position", t.position},
                        {"image_set", t.image.is_filler() ? nlohmann::json(nullptr)
                                                          : nlohmann::json(t.image.image_set)},
                        {"method", t.image.is_filler() ? nlohmann::json(nullptr)
                                                       : nlohmann::json(to_string(t.image.method))},
                        {"region", t.analysis_region.empty() ? nlohmann::json(nullptr)
                                                             : nlohmann::json(t.analysis_region)},
                        {"filler", t.image.is_filler()},
                        {"image", t.image.key()}});
    }
    subjects.push_back({{"id", s.index + 1}, {"trials", trials}});
  }
  nlohmann::json checks = nlohmann::json::array();
  for (const auto& c : plan.checks) {
    checks.push_back(
        {{"constraint", c.name}, {"measured", c.measured}, {"required", c.required}, {"ok", c.ok}});
  }
  return {{"seed", plan.seed}, {"subjects", subjects}, {"constraints", checks}};
}

void print_orders(const protocols::OrderPlan& plan) {
  for (const auto& s : plan.subjects) {
    std::cout << "order " << s.index + 1 << ':';
    for (const auto& t : s.trials)
      std::cout << ' ' << t.image.key()
                << (t.image.method == Method::original && !t.image.is_filler()
                        ? "@" + t.analysis_region
                        : "");
    std::cout << '\n';
  }
  std::cout << "\nconstraints (seed " << plan.seed << "):\n";
  for (const auto& c : plan.checks) {
    std::cout << "  " << (c.ok ? "ok    " : "FAILED") << "  " << c.name << ": " << c.measured
              << " (required " << c.required << ")\n";
  }
}

}  // namespace

void register_protocol_commands(CLI::App& root) {
  auto* group = root.add_subcommand("protocol", "Study protocols: trial orders");
  group->require_subcommand(1);

  struct OrderOptions {
    std::string file;
    int subjects = 18;
    std::optional<std::uint64_t> seed;
    bool json = false;
  };
  auto opts = std::make_shared<OrderOptions>();
  auto* order = group->add_subcommand(
      "order", "Print counterbalanced per-subject trial orders and check every constraint");
  order->add_option("FILE", opts->file, "Protocol file (TOML)")->required();
  order->add_option("--subjects", opts->subjects, "Number of subjects (order slots)")
      ->capture_default_str();
  order->add_option("--seed", opts->seed, "Random seed (default: the protocol's ordering.seed)");
  order->add_flag("--json", opts->json, "Print one JSON object on stdout");
  order->callback([opts] {
    const auto protocol = protocols::load_protocol(opts->file);
    const auto plan = protocols::generate_orders(protocol, opts->subjects,
                                                 opts->seed.value_or(protocol.ordering.seed));
    if (opts->json)
      print_json(orders_json(plan));
    else
      print_orders(plan);
    for (const auto& c : plan.checks) {
      if (!c.ok) throw ExitRequest{1};
    }
  });
}

}  // namespace persuade::app
