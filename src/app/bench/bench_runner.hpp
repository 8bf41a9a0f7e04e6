// SPDX-License-Identifier: Apache-2.0
#pragma once
// The bench scenarios: bring-up, a motion profile (ramp, hold, reversal,
// step, turn, stop) with command-to-feedback latency and tracking error,
// then fault injection (drive fault, bus silence, master stopped), each
// pass/fail with its measured figures. Any failure stops the motors first.
#include <nlohmann/json.hpp>

#include "app/bench/bench_target.hpp"

namespace followd::app::bench {

/// Runs every scenario on `target`, commanding the drives every
/// `command_period` (the servo loop's period, see servo_params()); the
/// report's "pass" is true when all passed.
[[nodiscard]] nlohmann::json run_bench(BenchTarget& target, core::Duration command_period);

}  // namespace followd::app::bench
