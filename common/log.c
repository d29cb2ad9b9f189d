#include "log.h"

#include <stdarg.h>
#include <time.h>
#include <unistd.h>

static const char *log_name = "spate";
static char log_namebuf[64];
static int log_quiet;

void log_init(const char *stage) {
    snprintf(log_namebuf, sizeof log_namebuf, "spate-%s", stage);
    log_name = log_namebuf;
}

const char *log_stage(void) { return log_name; }
void log_set_quiet(int quiet) { log_quiet = quiet; }

static void log_vprint(FILE *f, const char *tag, const char *fmt, va_list ap) {
    fprintf(f, "%s: %s", log_name, tag);
    vfprintf(f, fmt, ap);
    fputc('\n', f);
    fflush(f);
}

void log_info(const char *fmt, ...) {
    if (log_quiet) return;
    va_list ap;
    va_start(ap, fmt);
    log_vprint(stdout, "", fmt, ap);
    va_end(ap);
}

void log_warn(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    log_vprint(stderr, "warning: ", fmt, ap);
    va_end(ap);
}

void log_error(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    log_vprint(stderr, "error: ", fmt, ap);
    va_end(ap);
}

double log_wall(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

void log_progress_start(log_progress *pr, double t_start, double t_end) {
    pr->t_start = t_start;
    pr->t_end = t_end;
    pr->wall0 = log_wall();
    pr->last_print = pr->wall0;
    pr->tty = isatty(STDOUT_FILENO);
    pr->drawn = 0;
}

static void log_format_duration(char *buf, size_t n, double s) {
    if (s < 0 || s != s) s = 0;
    long t = (long)(s + 0.5);
    if (t >= 3600) snprintf(buf, n, "%ldh%02ldm", t / 3600, (t / 60) % 60);
    else if (t >= 60) snprintf(buf, n, "%ldm%02lds", t / 60, t % 60);
    else snprintf(buf, n, "%lds", t);
}

void log_progress_update(log_progress *pr, double t, long step, double rate) {
    double now = log_wall();
    double interval = pr->tty ? 0.2 : 5.0;
    if (log_quiet || now - pr->last_print < interval) return;
    pr->last_print = now;
    double span = pr->t_end - pr->t_start;
    double frac = span > 0 ? (t - pr->t_start) / span : 1.0;
    if (frac < 0) frac = 0;
    if (frac > 1) frac = 1;
    double wall = now - pr->wall0;
    double eta = frac > 0 ? wall * (1 - frac) / frac : 0;
    char ws[32], es[32];
    log_format_duration(ws, sizeof ws, wall);
    log_format_duration(es, sizeof es, eta);
    if (pr->tty) {
        int width = 24, filled = (int)(frac * width);
        char bar[32];
        for (int i = 0; i < width; i++) bar[i] = i < filled ? '#' : '.';
        bar[width] = 0;
        printf("\r%s: [%s] %5.1f%% t=%.4g s step %ld wall %s ETA %s %.3g Mpart-steps/s ", log_name,
               bar, 100 * frac, t, step, ws, es, rate * 1e-6);
        pr->drawn = 1;
    } else {
        printf("%s: %5.1f%% t=%.4g s step %ld wall %s ETA %s %.3g Mpart-steps/s\n", log_name,
               100 * frac, t, step, ws, es, rate * 1e-6);
    }
    fflush(stdout);
}

void log_progress_end(log_progress *pr) {
    if (pr->drawn) {
        printf("\n");
        fflush(stdout);
    }
    pr->drawn = 0;
}
