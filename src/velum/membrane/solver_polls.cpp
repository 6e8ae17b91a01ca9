#include "velum/membrane/solver_polls.hpp"

#include <CbcEventHandler.hpp>
#include <CbcModel.hpp>
#include <ClpEventHandler.hpp>
#include <ClpSolve.hpp>
#include <OsiClpSolverInterface.hpp>
#include <exception>

namespace velum::detail {

namespace {

// Both solvers clone their handler (Clp also into a presolved model): the
// clones share poll and error. A throw waits in *error for the solve's
// caller, and the solver is told to stop. False: stop (now or before).
bool polled(const std::function<void()>* poll, std::exception_ptr* error) {
  if (*error) return false;
  try {
    (*poll)();
  } catch (...) {
    *error = std::current_exception();
    return false;
  }
  return true;
}

class PollDuringSolve : public ClpEventHandler {
public:
  PollDuringSolve(const std::function<void()>* poll, std::exception_ptr* error) : poll_(poll), error_(error) {}
  ClpEventHandler* clone() const override { return new PollDuringSolve(*this); }
  int event(Event e) override {
    if (*error_) return 0;  // stop (status 5)
    if (e != endOfIteration) return ClpEventHandler::event(e);
    return polled(poll_, error_) ? -1 : 0;  // go on, or stop
  }

private:
  const std::function<void()>* poll_;
  std::exception_ptr* error_;
};

class PollDuringSearch : public CbcEventHandler {
public:
  PollDuringSearch(const std::function<void()>* poll, std::exception_ptr* error) : poll_(poll), error_(error) {}
  CbcEventHandler* clone() const override { return new PollDuringSearch(*this); }
  CbcAction event(CbcEvent e) override {
    if (*error_) return stop;
    if (e != node) return noAction;
    return polled(poll_, error_) ? noAction : stop;
  }

private:
  const std::function<void()>* poll_;
  std::exception_ptr* error_;
};

}  // namespace

void keep_our_signal_handlers(OsiClpSolverInterface& lp) {
  ClpSolve options;                // (OsiClp's default)
  options.setSpecialOption(2, 1);  // "interrupt handling - 0 yes, 1 no"
  lp.setSolveOptions(options);
}

void initial_solve_polled(OsiClpSolverInterface& lp, const std::function<void()>* poll) {
  std::exception_ptr error;
  if (poll) {
    const PollDuringSolve handler(poll, &error);
    lp.getModelPtr()->passInEventHandler(&handler);  // (a clone)
  }
  lp.initialSolve();
  if (error) std::rethrow_exception(error);
}

void branch_and_bound_polled(CbcModel& model, const std::function<void()>* poll) {
  std::exception_ptr error;
  if (poll) {
    const PollDuringSearch handler(poll, &error);
    model.passInEventHandler(&handler);  // (a clone)
  }
  model.branchAndBound();
  if (error) std::rethrow_exception(error);
}

}  // namespace velum::detail
