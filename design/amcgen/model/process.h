#pragma once
// Running gnuplot (or any program) without a shell, for the plots of `amcgen simulate`, `plot` and `design`.
#include <string>
#include <vector>

namespace amcgen {

/// Runs args[0] (looked up on PATH) with args, stdout to /dev/null, its stderr returned through
/// `err`. Returns the exit status, 128 when killed by a signal, or -1 with err set when it could
/// not be started.
int run_process(const std::vector<std::string>& args, std::string& err);

/// As run_process, with the program's standard output and standard error both in `output`.
int run_process_output(const std::vector<std::string>& args, std::string& output);

/// The informative line of gnuplot's error output: the `"FILE" line N: MESSAGE` line gnuplot
/// prints after echoing the offending script line, or else the last non-blank line.
std::string gnuplot_message(const std::string& text);

/// A gnuplot single-quoted string literal for s: a quote inside is written twice.
std::string gnuplot_quote(const std::string& s);

/// Draws png with gnuplot_exe running `script`, the variable outfile set to png + ".tmp" (and datadir,
/// when not empty, to that folder), then renames the image into place. Returns "" on success, else
/// "plot PNG: why" (gnuplot missing, its exit status and message, no image written), leaving no PNG.
std::string render_gnuplot(const std::string& gnuplot_exe, const std::string& script, const std::string& png,
                           const std::string& datadir = "");

}  // namespace amcgen
