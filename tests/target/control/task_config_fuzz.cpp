// libFuzzer target of the task parser: arbitrary bytes as the TOML text of a [task] table
// (target/control/task_config.hpp), read with the configuration layer and built into a Task.
// Checked: no crash, no UB, nothing thrown but config::ConfigError; a task that builds passes
// the controller's own validate(); and an accepted configuration written back as TOML (12
// significant digits) reads again without an issue.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "shared/config/config.hpp"
#include "target/control/task_config.hpp"

namespace {

using namespace imp;

void require(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  control::TaskConfig config;
  const config::Body body = [&](config::Section& s) { control::bind(s, config); };
  try {
    config::load_string(text, "fuzz.toml", body);
  } catch (const config::ConfigError&) {
    return 0;  // rejected with a message: fine
  }
  control::Task task;
  if (!control::build_task(config, task).empty()) return 0;
  require(control::validate(task).empty());

  const std::string written = config::to_toml(body);
  control::TaskConfig again;
  try {
    config::load_string(written, "written.toml",
                        [&](config::Section& s) { control::bind(s, again); });
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "written configuration does not read back: %s\n%s\n", e.what(),
                 written.c_str());
    std::abort();  // what to_toml wrote must read back
  }
  return 0;
}
