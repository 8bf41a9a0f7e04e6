// SPDX-License-Identifier: Apache-2.0
// Simulated devices arrive with the HAL issue; this keeps the target non-empty until then.
namespace followd::hal::sim {}
