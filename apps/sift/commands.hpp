#pragma once
// Each sub-command lives in its own cmd_<name>.cpp and registers itself on the top-level app.
// Commands are thin: parse flags, call the libraries, print (JSON on stdout with --json, logs on stderr).
#include <CLI/CLI.hpp>

namespace sift::app {

void add_contact_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_simulate_command(CLI::App& app);
void add_attempts_command(CLI::App& app);
void add_fit_command(CLI::App& app);
void add_predict_command(CLI::App& app);
void add_report_command(CLI::App& app);
void add_passage_command(CLI::App& app);
void add_study_command(CLI::App& app);
void add_explore_command(CLI::App& app);
void add_optimize_command(CLI::App& app);

}  // namespace sift::app
