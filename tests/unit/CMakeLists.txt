# SPDX-License-Identifier: Apache-2.0
followd_test(test_core unit SOURCES test_geometry.cpp test_planar_pose.cpp test_statistics.cpp LIBS followd::core)
followd_test(test_config unit SOURCES test_config.cpp LIBS followd::app)
# One folder per module (tests/unit/track, tests/unit/servo, ...).
followd_add_subdirs()
