#pragma once
/// @file
/// @brief The report's charts as standalone SVG documents: learning curves with confidence bands,
/// bar charts with confidence intervals, and heatmaps over a 2-D domain (e.g. the workspace).
///
/// Every chart is one `<svg>` element with `xmlns`, `width`, `height` and `viewBox` (so it can be
/// saved as a file or inlined in HTML), a `<title>`, a frame with numeric axis ticks, axis labels
/// and a legend (a colour bar for heatmaps). All text is XML-escaped; no coordinate is ever NaN or
/// infinite (non-finite data points are skipped, out-of-range ones clamped to the plot area). No
/// `id` attributes are used, so many charts can be inlined in one HTML page.
///
/// Drawn elements carry a `class`: `title`, `frame`, `grid`, `tick`, `tick-label`, `axis-label`,
/// `legend`, `band` (one `<polygon>` per run of finite band points), `mean-line`, `bar`,
/// `error-bar`, `bar-value`, `cell`, `colorbar`.
///
/// Colours follow the Okabe-Ito colour-blind-safe palette (`figure_palette`); heatmaps use the
/// perceptually uniform, colour-blind-safe viridis map with NaN cells light grey.
///
/// The parts: eval/figures/chart_inputs.hpp (`figure_palette`, `ChartOptions`, `Series`, `Bar`),
/// eval/figures/svg.hpp (the drawing primitives), eval/figures/line_chart.hpp (`line_chart_svg`),
/// eval/figures/bar_chart.hpp (`bar_chart_svg`) and eval/figures/heatmap.hpp (`heatmap_svg`).
#include "armxfer/eval/figures/chart_inputs.hpp"
#include "armxfer/eval/figures/svg.hpp"
#include "armxfer/eval/figures/line_chart.hpp"
#include "armxfer/eval/figures/bar_chart.hpp"
#include "armxfer/eval/figures/heatmap.hpp"
