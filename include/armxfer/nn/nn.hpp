#pragma once
/// @file
/// @brief The neural-network layer: activations, `Dense`, `BasicMlp`/`Mlp`, orthogonal
/// initialization, `Adam`, gradient clipping and the finite-difference gradient checker.
#include <armxfer/nn/activation.hpp>
#include <armxfer/nn/adam.hpp>
#include <armxfer/nn/dense.hpp>
#include <armxfer/nn/gradient_check.hpp>
#include <armxfer/nn/init.hpp>
#include <armxfer/nn/mlp.hpp>
