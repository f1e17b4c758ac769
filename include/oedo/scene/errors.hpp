#pragma once
// One exception type for every input the user can get wrong. Its message names the parameter,
// the value given and what is allowed; the CLI prints it and exits non-zero.
#include <stdexcept>
#include <string>

namespace oedo {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace oedo
