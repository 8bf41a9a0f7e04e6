// SPDX-License-Identifier: Apache-2.0
// Backends arrive with the HAL issue; this keeps the target non-empty until then.
namespace followd::hal::linux_backends {}
