#pragma once
/// @file
/// @brief The transfer layer: aligned recording, alignment strategies, the analytic and the
/// learned mappings between arms, transferred policies, and the UNN modular baseline.
#include <armxfer/transfer/aligned.hpp>
#include <armxfer/transfer/alignment.hpp>
#include <armxfer/transfer/analytic_mapping.hpp>
#include <armxfer/transfer/arm_mapping.hpp>
#include <armxfer/transfer/differentiable_mapping.hpp>
#include <armxfer/transfer/finetune.hpp>
#include <armxfer/transfer/mapping.hpp>
#include <armxfer/transfer/naive_mapping.hpp>
#include <armxfer/transfer/transferred.hpp>
#include <armxfer/transfer/unn.hpp>
