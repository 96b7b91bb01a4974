#pragma once
/// @file
/// @brief Aligned trajectories (report IV.4): the dataset (aligned/dataset.hpp), its recording
/// (aligned/recorder.hpp) and its file (aligned/file.hpp).
#include <armxfer/transfer/aligned/dataset.hpp>
#include <armxfer/transfer/aligned/file.hpp>
#include <armxfer/transfer/aligned/recorder.hpp>
