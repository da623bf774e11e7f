// Where the bundled data files are (scenario and model files, data tables,
// plot scripts). An installed library finds them relative to itself:
// <prefix>/<libdir>/libfchps_framework.so -> <prefix>/share/fchps. A library
// in the build tree finds them in the source tree. Environment variables
// (FCHPS_SCENARIO_DIR, FCHPS_MODEL_DIR, ...) are their users' business and
// come first there.
#pragma once

#include <string>

namespace fchps {

// <prefix>/share/fchps of an installed library; empty in the build tree.
const std::string& installed_data_dir();

// A bundled file or folder: `installed` under the installed data folder
// ("scenarios", "data/pulse_profile.csv"), else `in_source` under the
// source tree ("systems/scenarios", "tests/data/pulse_profile.csv").
std::string bundled_path(const std::string& installed, const std::string& in_source);

}  // namespace fchps
