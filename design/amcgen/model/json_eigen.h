#pragma once
// Eigen <-> JSON: matrices as nested row lists, complex vectors as [re, im] pairs.
// Non-finite numbers have no JSON spelling: they are written as null.
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

namespace amcgen {

nlohmann::json to_json_number(double x);
nlohmann::json to_json(const Eigen::MatrixXd& M);
nlohmann::json to_json_vector(const Eigen::VectorXd& v);
nlohmann::json to_json(const Eigen::VectorXcd& v);
/// Reads a nested-list matrix; throws std::invalid_argument on ragged or non-numeric input.
Eigen::MatrixXd matrix_from_json(const nlohmann::json& j);

}  // namespace amcgen
