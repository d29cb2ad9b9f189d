/* pingpong: the core-to-core latency of this machine, for the bench's scaling case.
 *
 * Two threads pinned to two CPUs hand a cache line back and forth (one atomic store, then a
 * spin on the other's answer); the time of a round trip over 2 is the one-way latency, how
 * long one core takes to see a line another core wrote. Every barrier, fork/join and
 * hand-over of particle data between the solver's threads pays it, so the 2-thread speed-up
 * of a small case moves with it (docs/speed.md). On this VM it has been 70-90 ns in some
 * minutes and 230-250 ns in others: the hypervisor places the two vCPUs near or far apart.
 *
 * Usage: pingpong [CPU_A CPU_B] (default 0 1). Prints "one_way_ns = N" (the median of 9
 * rounds of 20000 round trips); exit status 1 when the CPUs cannot be used. */
#define _GNU_SOURCE
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { PP_TRIPS = 20000, PP_ROUNDS = 9 };

static _Alignas(64) _Atomic long pp_flag = -2; /* -2: starting, -1: cannot pin, then 0, 1, ... */
static int pp_cpu_b;

static int pp_pin(int cpu) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    return pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

/* the answering side: says whether it runs on its CPU, then waits for each odd value and
 * answers with the next even one */
static void *pp_answer(void *arg) {
    long total = *(const long *)arg;
    if (pp_pin(pp_cpu_b)) {
        atomic_store(&pp_flag, -1);
        return NULL;
    }
    atomic_store(&pp_flag, 0);
    for (long i = 0; i < total; i++) {
        while (atomic_load_explicit(&pp_flag, memory_order_acquire) != 2 * i + 1) {
        }
        atomic_store_explicit(&pp_flag, 2 * i + 2, memory_order_release);
    }
    return NULL;
}

static double pp_now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int pp_cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    if (argc > 1 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
        printf("usage: pingpong [CPU_A CPU_B]\n"
               "The one-way core-to-core latency between two CPUs (default 0 and 1): the median\n"
               "of %d rounds of %d round trips of one cache line. Prints one_way_ns = N.\n",
               PP_ROUNDS, PP_TRIPS);
        return 0;
    }
    if (argc != 1 && argc != 3) {
        fprintf(stderr, "pingpong: expected no argument or two CPU numbers (see --help)\n");
        return 1;
    }
    int cpu_a = argc == 3 ? atoi(argv[1]) : 0;
    pp_cpu_b = argc == 3 ? atoi(argv[2]) : 1;
    if (pp_pin(cpu_a)) {
        fprintf(stderr, "pingpong: cannot run on CPU %d\n", cpu_a);
        return 1;
    }
    long total = (long)PP_TRIPS * PP_ROUNDS;
    pthread_t th;
    if (pthread_create(&th, NULL, pp_answer, &total)) {
        fprintf(stderr, "pingpong: cannot start the second thread\n");
        return 1;
    }
    long v;
    while ((v = atomic_load(&pp_flag)) == -2) {
    }
    if (v < 0) {
        pthread_join(th, NULL);
        fprintf(stderr, "pingpong: cannot run on CPU %d\n", pp_cpu_b);
        return 1;
    }
    double ns[PP_ROUNDS];
    for (int r = 0; r < PP_ROUNDS; r++) {
        double t0 = pp_now();
        for (long i = (long)r * PP_TRIPS; i < (long)(r + 1) * PP_TRIPS; i++) {
            atomic_store_explicit(&pp_flag, 2 * i + 1, memory_order_release);
            while (atomic_load_explicit(&pp_flag, memory_order_acquire) != 2 * i + 2) {
            }
        }
        ns[r] = 1e9 * (pp_now() - t0) / (2.0 * PP_TRIPS);
    }
    pthread_join(th, NULL);
    qsort(ns, PP_ROUNDS, sizeof ns[0], pp_cmp);
    printf("one_way_ns = %.0f\n", ns[PP_ROUNDS / 2]);
    return 0;
}
