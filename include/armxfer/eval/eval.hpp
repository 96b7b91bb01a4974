#pragma once
/// @file
/// @brief The evaluation layer: bootstrap confidence intervals, learning curves and bands,
/// transfer metrics, SVG charts and the study report.
#include "armxfer/eval/curves.hpp"
#include "armxfer/eval/escape.hpp"
#include "armxfer/eval/figures.hpp"
#include "armxfer/eval/report.hpp"
#include "armxfer/eval/statistics.hpp"
#include "armxfer/eval/transfer_metrics.hpp"
