#pragma once
// The model builders' one way to reject an input (chain_model.cpp, pkm_model.cpp, pkm_topology.cpp):
// "where: what" as std::invalid_argument, which the bindings turn into a ModelError naming the field.
#include <stdexcept>
#include <string>

namespace seapkm::detail {

[[noreturn]] inline void fail(const std::string& where, const std::string& what) {
  throw std::invalid_argument(where + ": " + what);
}

}  // namespace seapkm::detail
