# SPDX-License-Identifier: Apache-2.0
followd_library(redetect
  SOURCES params.cpp colour_signature.cpp context_colours.cpp detector.cpp loss_detector.cpp presence_check.cpp target_memory.cpp redetector.cpp kcf_appearance.cpp fixed_cost_model.cpp
  PUBLIC_LIBS followd::track followd::hal opencv_objdetect opencv_imgproc
  PRIVATE_LIBS fmt::fmt)
