#pragma once
// Clean stops on SIGTERM and SIGINT: the handler only records the signal; the
// step loop looks at it after each step, writes a checkpoint and ends the run
// by throwing StoppedBySignal, which the command turns into one message and
// exit status 128 + signal number (the shell's convention for a run ended by
// that signal).
#include <stdexcept>
#include <string>

namespace kilonova {

// Installs the handlers (one-shot: a second SIGINT or SIGTERM kills at once).
void install_stop_signal_handlers();

// The signal that asked the run to stop, or 0.
int stop_signal_received();

// "SIGTERM", "SIGINT", or "signal N".
std::string signal_name(int signal);

class StoppedBySignal : public std::runtime_error {
 public:
  StoppedBySignal(int signal, double time, long step, std::string checkpoint, std::string message)
      : std::runtime_error(std::move(message)),
        signal(signal),
        time(time),
        step(step),
        checkpoint(std::move(checkpoint)) {}
  int signal;
  double time;
  long step;
  std::string checkpoint;  // empty: no checkpoint could be written
};

}  // namespace kilonova
