#pragma once
// SIGINT / SIGTERM for the command line: a first signal while an output folder
// is being written asks the command to stop at the next progress report (the
// progress callback throws Interrupted, OutputDir's destructor removes the
// temporary folder, main prints "interrupted" and exits 128 + signal). A signal
// with no output folder in flight, or a second signal, removes the temporary
// folder (if any) with async-signal-safe calls and exits at once. A signal
// during OutputDir::commit (two renames) waits for the commit to finish, so an
// existing folder replaced with --force is never left half-moved.
#include <string>

namespace velum::app {

/// Thrown by the progress callback (and by OutputDir::commit) after a signal.
/// Deliberately not a std::exception, so that no `catch (std::exception&)` in
/// the library swallows it.
struct Interrupted {
  int signal = 0;
};

/// Installs the SIGINT/SIGTERM handlers and ignores SIGXFSZ (so that writing
/// past the file size limit fails with EFBIG and is reported like a full disk).
void install_interrupt_handlers();

/// The signal received so far (0 when none).
int interrupt_signal();

/// Throws Interrupted when a signal was received.
void throw_if_interrupted();

/// The temporary folder a fast exit removes ("" for none). Used by OutputDir.
void set_interrupt_cleanup(const std::string& folder);

/// Brackets OutputDir::commit: a signal meanwhile is only recorded.
void set_committing(bool committing);

/// "SIGINT", "SIGTERM", ...
const char* signal_name(int sig);

}  // namespace velum::app
