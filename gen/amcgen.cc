// amcgen: design-to-code toolchain for the ducted-fan aerial manipulator's controller.
#include <cstdio>
#include <exception>
#include <iostream>
#include <map>

#include "amcgen/model/error.h"
#include "commands.h"

int main(int argc, char** argv) {
  CLI::App app{"amcgen: design, verify and generate the flight and interaction controller of a "
               "ducted-fan aerial manipulator"};
  app.set_version_flag("--version", std::string("amcgen ") + AMCGEN_VERSION);
  app.require_subcommand(1);
  std::map<const CLI::App*, amcgen::cli::Runner> runners;
  for (auto add : {amcgen::cli::add_analyze, amcgen::cli::add_lyap, amcgen::cli::add_simulate,
                    amcgen::cli::add_arm, amcgen::cli::add_bound, amcgen::cli::add_design,
                    amcgen::cli::add_verify, amcgen::cli::add_plot, amcgen::cli::add_generate,
                    amcgen::cli::add_build, amcgen::cli::add_equiv, amcgen::cli::add_sitl,
                    amcgen::cli::add_log2csv, amcgen::cli::add_all,
                    amcgen::cli::add_regenerate, amcgen::cli::add_identify, amcgen::cli::add_contact,
                    amcgen::cli::add_campaign, amcgen::cli::add_campaign_merge}) {
    auto run = add(app);
    runners[app.get_subcommands({}).back()] = run;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);  // --help, --version
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;  // a bad command line is bad input
  }
  try {
    for (auto* sub : app.get_subcommands())
      if (auto it = runners.find(sub); it != runners.end()) return it->second();
    return 2;
  } catch (const amcgen::InputError& e) {
    std::cerr << "amcgen: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "amcgen: error: " << e.what() << "\n";
    return 1;
  }
}
