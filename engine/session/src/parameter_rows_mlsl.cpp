// The mlsl method's rows of the parameter table, optimizer.mlsl.* (felis/polish/mlsl.hpp).
#include "parameter_rows.hpp"

// Designated initialisers: see parameters.cpp.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

namespace felis::parameter_rows {

namespace {

template <int MlslSettings::*field>
Parameter integer_row(const char* key, int low, int high, const char* tooltip) {
  return {
      .key = key,
      .type = ParameterType::kInteger,
      .default_value = integer(MlslSettings{}.*field),
      .low = static_cast<double>(low),
      .high = static_cast<double>(high),
      .tooltip = tooltip,
      .get = [](const Session& s) -> ParameterValue { return integer(s.optimizer.mlsl.*field); },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.mlsl.*field = as_int(v); },
  };
}

template <double MlslSettings::*field>
Parameter tolerance_row(const char* key, const char* tooltip) {
  return {
      .key = key,
      .type = ParameterType::kReal,
      .default_value = MlslSettings{}.*field,
      .low = 0.0,
      .high = kInf,
      .high_open = true,
      .tooltip = tooltip,
      .get = [](const Session& s) -> ParameterValue { return s.optimizer.mlsl.*field; },
      .set = [](Session& s, const ParameterValue& v) { s.optimizer.mlsl.*field = as_real(v); },
  };
}

}  // namespace

void add_mlsl_rows(std::vector<Parameter>& rows) {
  rows.push_back(integer_row<&MlslSettings::units>(
      "optimizer.mlsl.units", 1, 1'000'000,
      "mlsl: units (MLSL runs) one `felis optimize` runs when --iterations is not given"));
  rows.push_back(integer_row<&MlslSettings::max_evaluations>(
      "optimizer.mlsl.max_evaluations", 1, 10'000'000,
      "mlsl: J evaluations of one unit (one NLopt MLSL run), local searches included"));
  rows.push_back(integer_row<&MlslSettings::samples>(
      "optimizer.mlsl.samples", 0, 100'000,
      "mlsl: Sobol samples per MLSL iteration (0: NLopt's default, 4)"));
  rows.push_back(integer_row<&MlslSettings::local_max_evaluations>(
      "optimizer.mlsl.local_max_evaluations", 1, 10'000'000,
      "mlsl: most evaluations of one local L-BFGS search"));
  rows.push_back(tolerance_row<&MlslSettings::local_ftol_rel>(
      "optimizer.mlsl.local_ftol_rel",
      "mlsl: the local L-BFGS's relative tolerance on J (0: off)"));
  rows.push_back(tolerance_row<&MlslSettings::local_xtol_rel>(
      "optimizer.mlsl.local_xtol_rel",
      "mlsl: the local L-BFGS's relative tolerance on the decision vector (0: off)"));
  rows.push_back(integer_row<&MlslSettings::memory>("optimizer.mlsl.memory", 1, 1000,
                                                    "mlsl: the local L-BFGS's stored corrections"));
}

}  // namespace felis::parameter_rows
