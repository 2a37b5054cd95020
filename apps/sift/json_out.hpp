#pragma once
// JSON pieces shared by the commands: the run JSON of the workflows library (sift/workflows/run_json.hpp,
// its one implementation), under the names the commands have always called it by.
#include "sift/workflows/run_json.hpp"

namespace sift::app {

using workflows::hazard_json;
using workflows::load_data_file;
using workflows::number;
using workflows::run_from_json;
using workflows::run_json;
using workflows::window_json;

}  // namespace sift::app
