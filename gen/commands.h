#pragma once
// The amcgen subcommands. Each registers its options on the CLI11 app and returns a runner.
// Exit status contract: 0 success, 1 a check failed (report written), 2 invalid input.
#include <CLI/CLI.hpp>
#include <functional>

namespace amcgen::cli {

using Runner = std::function<int()>;

Runner add_analyze(CLI::App& app);
Runner add_lyap(CLI::App& app);
Runner add_simulate(CLI::App& app);
Runner add_arm(CLI::App& app);
Runner add_bound(CLI::App& app);
Runner add_design(CLI::App& app);
Runner add_verify(CLI::App& app);
Runner add_plot(CLI::App& app);
Runner add_generate(CLI::App& app);
Runner add_build(CLI::App& app);
Runner add_equiv(CLI::App& app);
Runner add_sitl(CLI::App& app);
Runner add_log2csv(CLI::App& app);
Runner add_all(CLI::App& app);
Runner add_regenerate(CLI::App& app);
Runner add_identify(CLI::App& app);
Runner add_contact(CLI::App& app);
Runner add_campaign(CLI::App& app);
Runner add_campaign_merge(CLI::App& app);

}  // namespace amcgen::cli
