// SPDX-License-Identifier: Apache-2.0
// Backends are one file group each (v4l2_*, canopen_*, modbus_*, gpio_*).
#include "hal/status.hpp"
