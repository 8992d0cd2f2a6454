// The model file (YAML, docs/formats.md "Model file") read by the C++ library itself, with the
// Python loader's checks and messages (seapkm.load_model): the same files are accepted, the same
// PkmModel is built, and a broken file gives the same one-line error, starting with the same field
// path (e.g. "model.yaml: limbs[2].joints[1].axis: expected 3 numbers, got 2").
//
// YAML is parsed by yaml-cpp; the values are typed as PyYAML's safe loader types them (YAML 1.1
// booleans, integers and nulls, YAML 1.2 floats such as 1e-5), so a value is a number, a string or
// a boolean in both languages alike. Hostile input fails with a clear ModelError, never undefined
// behaviour: at most 16 MiB of UTF-8 text (no control characters), at most 32 levels of nesting,
// and aliases only while the document they expand to has at most 10^6 values (an alias referring
// to a node that contains it is refused) — the limits of docs/formats.md "Limits of the file
// readers".
//
// Reading allocates and throws: call it before a control loop, never inside it.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "seapkm/model/pkm_model.hpp"
#include "seapkm/model/pkm_spec.hpp"

namespace seapkm {

// A model file that cannot be read or does not follow the schema; what() is one line naming the
// file (when read from a path) and the field.
class ModelError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

inline constexpr std::size_t kModelFileMaxBytes = std::size_t(16) << 20;  // 16 MiB
inline constexpr int kModelFileMaxDepth = 32;                            // nesting levels
inline constexpr std::size_t kModelFileMaxValues = 1000000;              // values after alias expansion

// A validated model file: the model built from it and the fields the model does not keep.
struct ModelFile {
  std::string name;                 // `name` (default "pkm")
  std::vector<std::string> task;    // platform.task by name (default x y z a b c)
  std::vector<double> stroke;       // [n_a] actuators.stroke (inf = no limit), empty when not given
  std::vector<double> force_limit;  // [n_a] actuators.force_limit, likewise
  PkmSpec spec;                     // what the model was built from (fixed joints merged)
  PkmModel model;                   // validated, topology checked at home
};

// Reads a model file: a regular file of at most 16 MiB. Errors: "PATH: FIELD: what".
ModelFile read_model_yaml(const std::string& path);

// The same from the text of a model file. Errors: "SOURCE: FIELD: what" ("FIELD: what" when
// source is empty).
ModelFile parse_model_yaml(const std::string& text, const std::string& source = "");

}  // namespace seapkm
