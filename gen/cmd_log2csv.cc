// amcgen log2csv LOG [-o CSV]
// The flight application's binary log of every control step (templates/runtime/log.hpp) as CSV, one
// line per period (CSV defaults to LOG with the extension .csv). Exit status: 0 written, 2 not a log.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "amcgen/model/file_io.h"
#include "codegen/flight_log.h"
#include "commands.h"

namespace amcgen::cli {

Runner add_log2csv(CLI::App& app) {
  struct Opts {
    std::string log, csv;
  };
  auto o = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("log2csv", "Convert a flight log (amc_flight --log) to CSV");
  sub->add_option("LOG", o->log, "a binary log written by amc_flight")->required();
  sub->add_option("-o,--out", o->csv, "the CSV file (default: LOG with the extension .csv)");
  return [o]() -> int {
    long partial = 0;
    const codegen::FlightLogTable t = codegen::read_flight_log(o->log, &partial);
    const std::string csv = o->csv.empty() ? std::filesystem::path(o->log).replace_extension(".csv").string() : o->csv;
    write_file_atomic(csv, codegen::flight_log_csv(t));
    std::cout << fmt::format("{}: {} records of {} columns to {}{}\n", o->log, t.rows.size(), t.columns.size(), csv,
                             partial ? fmt::format(" ({} bytes of a partial last record dropped)", partial) : "");
    return 0;
  };
}

}  // namespace amcgen::cli
