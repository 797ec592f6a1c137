/* stance — the support-surface translation of Kaminishi et al. 2019, Eq 6: the floor
 * moves 3 cm in 200 ms along a horizontal direction θ with the quintic
 *   y(s) = A (10 s^3 - 15 s^4 + 6 s^5),  s = (t - onset) / T,  0 <= s <= 1
 * (the paper's 30(t/200)^3 - 45(t/200)^4 + 18(t/200)^5 cm with A = 3 cm, T = 200 ms),
 * so velocity and acceleration are zero at both ends. Direction (Henry et al. 1998, as
 * the paper): the translation is cos θ · right + sin θ · forward — 0° rightward, 90°
 * forward, 180° leftward, 270° backward. OpenSim axes: X forward, Y up, Z right, so the
 * floor moves by y(s) (sin θ, 0, cos θ). */
#ifndef STANCE_PERTURB_H
#define STANCE_PERTURB_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct stance_perturb {
    int    enabled;          /* 0: the floor stays put                              */
    double direction_deg;    /* θ, degrees                                          */
    double onset;            /* s                                                   */
    double amplitude;        /* m (paper: 0.03)                                     */
    double duration;         /* s (paper: 0.2)                                      */
} stance_perturb;

/* the paper's translation in direction θ starting at onset */
void stance_perturb_paper(stance_perturb *p, double direction_deg, double onset);

/* the translation of Eq 6 with another size: amplitude m in rise s (the paper: 0.03 m in
 * 0.2 s, a peak speed of 1.875 amplitude / rise) */
void stance_perturb_sized(stance_perturb *p, double direction_deg, double onset,
                          double amplitude, double rise);

/* STANCE_PERTURB_AMPLITUDE, STANCE_PERTURB_RISE: the paper's size */
#define STANCE_PERTURB_AMPLITUDE 0.03
#define STANCE_PERTURB_RISE      0.2

/* floor displacement from its start, velocity and acceleration at time t (ground, m) */
void stance_perturb_eval(const stance_perturb *p, double t, double pos[3], double vel[3],
                         double acc[3]);

#ifdef __cplusplus
}
#endif

#endif
