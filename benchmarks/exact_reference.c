/* Reference backward induction over count vectors, single thread, for benchmarks/exact_speed.py.

   The yardstick of the exact solver (paper §III-B.5), never shipped in the package. States are
   the count vectors of sum k over N intervals, ranked in each layer by the combinatorial number
   system (colex rank of the combination c_j = p_j + j - 1 of the prefix sums p_j, j = 1..N-1),
   as backend/demoshape/planning/states.py does. For every layer k = T-1..0 it walks the layer's
   vectors in rank order, ranks the N successors m + e_i, gathers their values, forms
   Q[a] = sum_i P[a, i] W(m + e_i) for both objectives, rounds to 12 decimals and keeps the lowest
   best action (the package's tie rule), and stores the chosen action.

   Input file (text): N T objective(0 deviation, 1 paper), then N target counts, then the N x N
   matrix P row by row. Output on stdout: one JSON line; the actions of layers 0..T-1, one byte
   each in rank order, go to the optional second argument's file.

   cc -O2 -o exact_reference exact_reference.c -lm
*/
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define MAXN 32

static int64_t binom[128][MAXN + 1];

static double rounded(double x) { return nearbyint(x * 1e12) / 1e12; }

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: exact_reference INPUT [ACTIONS_OUT]\n");
        return 2;
    }
    FILE *in = fopen(argv[1], "r");
    int n, t, objective;
    if (!in || fscanf(in, "%d %d %d", &n, &t, &objective) != 3 || n < 2 || n > MAXN) {
        fprintf(stderr, "bad input\n");
        return 2;
    }
    int target[MAXN];
    double p[MAXN][MAXN];
    for (int i = 0; i < n; i++) fscanf(in, "%d", &target[i]);
    for (int a = 0; a < n; a++)
        for (int i = 0; i < n; i++) fscanf(in, "%lf", &p[a][i]);
    fclose(in);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (int r = 0; r < 128; r++)
        for (int j = 0; j <= MAXN; j++)
            binom[r][j] = j == 0 ? 1 : (r == 0 ? 0 : binom[r - 1][j - 1] + binom[r - 1][j]);
    int64_t top = binom[t + n - 1][n - 1];
    double *dev_next = malloc(sizeof(double) * top), *ret_next = malloc(sizeof(double) * top);
    double *dev_here = malloc(sizeof(double) * top), *ret_here = malloc(sizeof(double) * top);
    unsigned char *actions = malloc(binom[t + n - 1][n]);
    int64_t layer_start[MAXN * 8];
    layer_start[0] = 0;
    for (int k = 0; k < t; k++) layer_start[k + 1] = layer_start[k] + binom[k + n - 1][n - 1];

    int c[MAXN + 1], counts[MAXN];
    for (int k = t; k >= 0; k--) {
        int64_t size = binom[k + n - 1][n - 1];
        for (int j = 1; j < n; j++) c[j] = j - 1; /* all of k in the last interval */
        c[n] = k + n - 1;
        for (int64_t r = 0; r < size; r++) {
            for (int i = 0; i < n; i++) counts[i] = c[i + 1] - (i ? c[i] : -1) - 1;
            int gap = 0, over = 0;
            for (int i = 0; i < n; i++) {
                int d = target[i] - counts[i];
                gap += d < 0 ? -d : d;
                over += d < 0 ? -d : 0;
            }
            if (k == t) {
                dev_here[r] = gap / (2.0 * t);
                ret_here[r] = -gap;
            } else {
                /* successor of interval i: terms j <= i unchanged, terms j > i use c_j + 1 */
                int64_t suffix[MAXN + 1], prefix = 0;
                suffix[n] = 0;
                for (int j = n - 1; j >= 1; j--) suffix[j] = suffix[j + 1] + binom[c[j] + 1][j];
                double gd[MAXN], gr[MAXN];
                for (int i = 0; i < n; i++) {
                    if (i >= 1) prefix += binom[c[i]][i];
                    int64_t s = prefix + suffix[i + 1];
                    gd[i] = dev_next[s];
                    gr[i] = ret_next[s];
                }
                int best = 0;
                double best_key = 0, best_dev = 0, best_ret = 0;
                for (int a = 0; a < n; a++) {
                    double qd = 0, qr = 0;
                    for (int i = 0; i < n; i++) {
                        qd += p[a][i] * gd[i];
                        qr += p[a][i] * gr[i];
                    }
                    double key = objective == 0 ? rounded(qd) : -rounded(qr);
                    if (a == 0 || key < best_key) {
                        best = a;
                        best_key = key;
                        best_dev = qd;
                        best_ret = qr;
                    }
                }
                actions[layer_start[k] + r] = (unsigned char)best;
                dev_here[r] = best_dev;
                ret_here[r] = best_ret - (k > 0 ? over : 0);
            }
            /* next combination in colex order */
            int j = 1;
            while (j < n - 1 && c[j] + 1 == c[j + 1]) j++;
            c[j]++;
            for (int i = 1; i < j; i++) c[i] = i - 1;
        }
        double *swap = dev_next; dev_next = dev_here; dev_here = swap;
        swap = ret_next; ret_next = ret_here; ret_here = swap;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double seconds = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
    printf("{\"expected_deviation\": %.17g, \"expected_return\": %.17g, \"seconds\": %.3f}\n",
           dev_next[0], ret_next[0], seconds);
    if (argc > 2) {
        FILE *out = fopen(argv[2], "wb");
        fwrite(actions, 1, layer_start[t], out);
        fclose(out);
    }
    return 0;
}
