// A stop asked for from outside a run (SIGINT, SIGTERM): the integrator ends
// at its next residual evaluation and the run keeps everything it wrote;
// the Simulation reports it as interrupted(), not as a failure.
#pragma once

namespace fchps {

void request_stop();  // async-signal-safe: a signal handler may call it
bool stop_requested();
void clear_stop_request();

}  // namespace fchps
