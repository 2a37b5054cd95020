// sift: DEM of vibrating screens coupled with screening process models.
// Exit status: 0 success, 2 bad input (the message names field, value, allowed range), 1 other failure.
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "sift/core/errors.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sift: vibrating-screen DEM, process models and their calibration"};
  app.require_subcommand(1);
  app.set_version_flag("--version", SIFT_VERSION);
  sift::app::add_contact_command(app);
  sift::app::add_bench_command(app);
  sift::app::add_simulate_command(app);
  sift::app::add_attempts_command(app);
  sift::app::add_fit_command(app);
  sift::app::add_predict_command(app);
  sift::app::add_report_command(app);
  sift::app::add_passage_command(app);
  sift::app::add_study_command(app);
  sift::app::add_explore_command(app);
  sift::app::add_optimize_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const sift::core::InputError& e) {
    std::fprintf(stderr, "sift: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sift: failure: %s\n", e.what());
    return 1;
  }
  return 0;
}
