/* test_adapt.c - ss_adapt_* against the Python reference of the ONLINE spec
 * (runtime/tests/adapt_ref.py, numpy float64, the spec line by line): seeded drives with
 * skipped updates, NaN v_x, NaN currents, a change of ground (of the yaw response, and of
 * the turning resistance: ss_adapt_update_currents), bad inputs and bad configurations.
 * Usage: test_adapt DIR (DIR/adapt.txt from adapt_ref.py). Closing line "N passed, N failed".
 *
 * Tolerances: double |C - Python| <= 1e-15 |Python| (the same operations in the same
 * order: in practice 0); float |C - Python| <= 1e-3 max(|Python|, the state's scale: 1/b_prior
 * for k, the prior variances for P_k and P_g, 1 for g and the monitors, 1e-3 t for t and
 * the hold time, current_threshold for c_i, 1 m/s for dv_hold), holds and flags compared
 * where every monitor is at least 1e-2 (relative) away from its threshold. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "skidsteer.h"

#ifdef SS_REAL_FLOAT
#define REL 1e-3
#else
#define REL 1e-15
#endif

static long passed, failed;
static int shown;
static double worst; /* largest |C - Python| / (the tolerance's scale), i.e. relative */

static void check(int ok, const char *what, const char *line)
{
    if (ok) {
        passed++;
        return;
    }
    failed++;
    if (shown++ < 20)
        fprintf(stderr, "FAIL %s: %.160s\n", what, line);
}

static int close_rel(double c, double p, double scale)
{
    double s = fabs(p) > scale ? fabs(p) : scale, d = fabs(c - p);
    if (s > 0 && d / s > worst)
        worst = d / s;
    return d <= REL * s;
}

int main(int argc, char **argv)
{
    char path[1024], buf[4096], copy[4096], *f[40];
    FILE *in;
    ss_adapt_config cfg = ss_adapt_config_default();
    ss_adapt_state st;
    double scale_k = 1, scale_Pk = 1, scale_Pg = 1;
    long rows = 0, cfgs = 0, refused = 0;
    int have = 0;
    if (argc != 2) {
        fprintf(stderr, "usage: %s DIR\n", argv[0]);
        return 2;
    }
    snprintf(path, sizeof path, "%s/adapt.txt", argv[1]);
    in = fopen(path, "r");
    if (in == NULL) {
        perror(path);
        return 2;
    }
    /* the defaults leave b_prior unset: init refuses them */
    check(ss_adapt_init(&st, &cfg) == SS_BAD_ARGUMENT, "defaults need b_prior", "(defaults)");
    check(ss_adapt_init(NULL, &cfg) == SS_BAD_ARGUMENT, "NULL state", "(NULL)");
    while (fgets(buf, sizeof buf, in) != NULL) {
        int n = 0, k;
        char *tok;
        memcpy(copy, buf, sizeof buf);
        for (tok = strtok(buf, " \n"); tok != NULL && n < 40; tok = strtok(NULL, " \n"))
            f[n++] = tok;
        if (n == 22 && strcmp(f[0], "CFG") == 0) {
            ss_real *fields[19];
            ss_status s;
            fields[0] = &cfg.b_prior, fields[1] = &cfg.b_prior_sigma;
            fields[2] = &cfg.gain_prior, fields[3] = &cfg.gain_prior_sigma;
            fields[4] = &cfg.q_k, fields[5] = &cfg.q_g, fields[6] = &cfg.sigma_r;
            fields[7] = &cfg.sigma_v, fields[8] = &cfg.dv_min, fields[9] = &cfg.v_min;
            fields[10] = &cfg.tau, fields[11] = &cfg.nis_threshold;
            fields[12] = &cfg.current_base, fields[13] = &cfg.current_per_dv;
            fields[14] = &cfg.current_yaw_min, fields[15] = &cfg.steady_tol;
            fields[16] = &cfg.steady_time, fields[17] = &cfg.current_drift;
            fields[18] = &cfg.current_threshold;
            for (k = 0; k < 19; k++)
                *fields[k] = (ss_real)strtod(f[2 + k], NULL);
            memset(&st, 0x5a, sizeof st);
            s = ss_adapt_init(&st, &cfg);
            check((int)s == atoi(f[21]), "init status", copy);
            have = s == SS_OK;
            if (have) {
                ss_real b, sb;
                scale_k = 1 / (double)cfg.b_prior;
                scale_Pk = (double)st.P_k;
                scale_Pg = (double)st.P_g;
                check(ss_adapt_b_eq(&st, &b, &sb) == SS_OK
                          && fabs((double)(b - cfg.b_prior)) <= 1e-6 * (double)cfg.b_prior
                          && fabs((double)(sb - cfg.b_prior_sigma))
                                 <= 1e-5 * (double)cfg.b_prior_sigma,
                      "init: b_eq and sigma_b are the prior's", copy);
            } else {
                /* an update with a refused configuration is refused too */
                ss_adapt_config good = ss_adapt_config_default();
                ss_adapt_state s2;
                good.b_prior = 1, good.b_prior_sigma = (ss_real)0.1;
                check(ss_adapt_init(&s2, &good) == SS_OK, "control: a good config", copy);
                check(ss_adapt_update(&s2, &cfg, 0, 1, 1, (ss_real)0.01, 0) == SS_BAD_ARGUMENT
                          && s2.n == 0,
                      "update with a bad config", copy);
            }
            cfgs++;
            continue;
        }
        if (n == 22 && strcmp(f[0], "ROW") == 0 && have) {
            ss_adapt_state before = st;
            double il = strtod(f[6], NULL), ir = strtod(f[7], NULL);
            ss_status s;
            double p[11];
            int want = atoi(f[8]);
            /* rows without currents go through ss_adapt_update (its NaN currents) */
            if (il != il && ir != ir)
                s = ss_adapt_update(&st, &cfg, (ss_real)strtod(f[1], NULL),
                                    (ss_real)strtod(f[2], NULL), (ss_real)strtod(f[3], NULL),
                                    (ss_real)strtod(f[4], NULL), (ss_real)strtod(f[5], NULL));
            else
                s = ss_adapt_update_currents(&st, &cfg, (ss_real)strtod(f[1], NULL),
                                             (ss_real)strtod(f[2], NULL),
                                             (ss_real)strtod(f[3], NULL),
                                             (ss_real)strtod(f[4], NULL),
                                             (ss_real)strtod(f[5], NULL), (ss_real)il,
                                             (ss_real)ir);
            for (k = 0; k < 7; k++)
                p[k] = strtod(f[9 + k], NULL);
            for (k = 0; k < 3; k++)
                p[8 + k] = strtod(f[18 + k], NULL);
            rows++;
            check((int)s == want, "update status", copy);
            if (s != SS_OK) {
                refused++;
                check(memcmp(&before, &st, sizeof st) == 0, "refused update keeps the state",
                      copy);
            }
            check(st.n == atol(f[16]), "n", copy);
            check(close_rel(st.k, p[0], scale_k) && close_rel(st.P_k, p[1], scale_Pk)
                      && close_rel(st.g, p[2], 1) && close_rel(st.P_g, p[3], scale_Pg)
                      && close_rel(st.m_r, p[4], 1) && close_rel(st.m_v, p[5], 1)
                      && close_rel(st.t, p[6], 0)
                      && close_rel(st.c_i, p[8], (double)cfg.current_threshold)
                      && close_rel(st.dv_hold, p[9], 1)
                      && close_rel(st.t_hold, p[10], 1e-3 * p[6]),
                  "state", copy);
#ifdef SS_REAL_FLOAT
            if (fabs(p[4] - (double)cfg.nis_threshold) > 1e-2
                && fabs(p[5] - (double)cfg.nis_threshold) > 1e-2
                && fabs(p[8] - (double)cfg.current_threshold)
                       > 1e-2 * (double)cfg.current_threshold)
#endif
            {
                check(st.holds == atoi(f[17]), "holds", copy);
                check(st.flags == atoi(f[21]), "flags", copy);
            }
            continue;
        }
        if (n > 0)
            check(0, "malformed line (or rows after a refused configuration)", copy);
    }
    fclose(in);
    {
        /* the outputs: b_eq = 1/k, sigma_b = sqrt(P_k)/k^2, gain, sigma_gain = sqrt(P_g) */
        ss_adapt_state s = st;
        ss_real b, sb, g, sg;
        check(ss_adapt_b_eq(&s, &b, &sb) == SS_OK && b == 1 / s.k
                  && sb == (ss_real)sqrt((double)s.P_k) / (s.k * s.k),
              "b_eq outputs", "(last state)");
        check(ss_adapt_gain(&s, &g, &sg) == SS_OK && g == s.g, "gain outputs", "(last state)");
        check(ss_adapt_b_eq(&s, NULL, NULL) == SS_OK && ss_adapt_b_eq(NULL, &b, NULL)
                  == SS_BAD_ARGUMENT,
              "NULL outputs / state", "(last state)");
        s.k = 0;
        check(ss_adapt_b_eq(&s, &b, &sb) == SS_NOT_FINITE, "k = 0: b_eq not finite", "(k 0)");
    }
    printf("ss_adapt_* (%s): %ld configurations, %ld updates (%ld refused); max |C - Python| "
           "%.3g relative (tolerance %.0e)\n",
           sizeof(ss_real) == 4 ? "float" : "double", cfgs, rows, refused, worst, REL);
    if (rows == 0)
        check(0, "no rows", path);
    printf("%ld passed, %ld failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
