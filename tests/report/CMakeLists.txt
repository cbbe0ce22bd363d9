# Report tests: ticks and mapping, decimation, figures (size, not blank), determinism, robustness.
# SPDX-License-Identifier: MIT
pfr_gtest(test_report
  SOURCES test_plot.cpp test_figures.cpp
  LIBS pfr_report)
