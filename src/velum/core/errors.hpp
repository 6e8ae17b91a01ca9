#pragma once
// Typed exceptions of the Velum library. The app turns them into messages and
// exit codes (README: 3 = bad input, 1 = internal error). Every message starts
// with the name of the function that threw and names the offending element.
#include <stdexcept>
#include <string>

namespace velum {

class Error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};
/// The input (mesh, parameters) is not acceptable: exit code 3.
class InvalidInputError : public Error {
public:
  using Error::Error;
};
/// A mesh has the wrong topology for the operation (non-manifold, ...): exit code 3.
class TopologyError : public InvalidInputError {
public:
  using InvalidInputError::InvalidInputError;
};
/// A file cannot be read or written: exit code 3 for reading, 1 for writing.
class IOError : public Error {
public:
  using Error::Error;
};
/// A numerical solver failed (factorization, LP/MILP): exit code 1.
class SolverError : public Error {
public:
  using Error::Error;
};

}  // namespace velum
