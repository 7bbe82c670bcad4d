/* The shared object IPOPT's Pardiso loader finds (SONAME libpardiso.so): it forwards
 * `pardisoinit` and `pardiso` (the pre-4.0 Pardiso calling convention, which IPOPT 3.11's loader
 * uses when the library does not export `pardiso_ipopt_newinterface`) to the functions lvsim
 * registers right after loading it — lvsim's own sparse LDL^T (`lvsim_sparse`), see
 * `lvsim_trajopt::linsolve`. No numerics here. */
typedef void (*lvsim_pardisoinit_t)(void *pt, const int *mtype, int *iparm);
typedef void (*lvsim_pardiso_t)(void **pt, const int *maxfct, const int *mnum, const int *mtype,
                                const int *phase, const int *n, const double *a, const int *ia,
                                const int *ja, const int *perm, const int *nrhs, int *iparm,
                                const int *msglvl, double *b, double *x, int *error);

static lvsim_pardisoinit_t registered_init = 0;
static lvsim_pardiso_t registered_pardiso = 0;

void lvsim_pardiso_register(lvsim_pardisoinit_t init, lvsim_pardiso_t pardiso) {
    registered_init = init;
    registered_pardiso = pardiso;
}

void pardisoinit(void *pt, const int *mtype, int *iparm) {
    if (registered_init) {
        registered_init(pt, mtype, iparm);
    }
}

void pardiso(void **pt, const int *maxfct, const int *mnum, const int *mtype, const int *phase,
             const int *n, const double *a, const int *ia, const int *ja, const int *perm,
             const int *nrhs, int *iparm, const int *msglvl, double *b, double *x, int *error) {
    if (!registered_pardiso) {
        *error = -99; /* not registered: IPOPT reports a fatal linear-solver error */
        return;
    }
    registered_pardiso(pt, maxfct, mnum, mtype, phase, n, a, ia, ja, perm, nrhs, iparm, msglvl,
                       b, x, error);
}
