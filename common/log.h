/* log: messages, errors and progress for every spate stage.
 *
 * Every stage calls log_init("solve") first; messages then carry the stage name:
 *   spate-solve: error: case.ini:12: key 'dx': must be > 0
 * Errors are reported with log_error() and returned as -1 to the caller; only main() exits.
 * log_progress_* draws a one-line progress bar on a terminal (time, percent, ETA, rate) and
 * prints plain log lines at most every few seconds when stdout is not a terminal. */
#ifndef SPATE_LOG_H
#define SPATE_LOG_H

#include <stdio.h>

void log_init(const char *stage);
const char *log_stage(void);
void log_set_quiet(int quiet);
void log_info(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void log_warn(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void log_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
/* Wall-clock seconds since an arbitrary fixed point (monotonic). */
double log_wall(void);

typedef struct {
    double t_start, t_end; /* simulated time span of the run (s) */
    double wall0;          /* wall clock at start */
    double last_print;     /* wall clock of the last line drawn */
    int tty;               /* stdout is a terminal */
    int drawn;             /* a bar is on screen and needs a newline */
} log_progress;

void log_progress_start(log_progress *pr, double t_start, double t_end);
/* t: simulated time now; step: step count; rate: particle-steps per second so far. */
void log_progress_update(log_progress *pr, double t, long step, double rate);
void log_progress_end(log_progress *pr);

#endif
