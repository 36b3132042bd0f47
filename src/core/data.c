/* jk_data: every mutable array in one allocation. */
#include <stdio.h>
#include <stdlib.h>

#include "core.h"

/* ------------------------------------------------------------------- data */

/* the deepest nesting: jk_rk4 (13 nv + 2 nq) around jk_aba (45 nbody +
 * 13 nv; with mimic joints an RNEA pass, 18 nbody, or CRBA's 10 nbody), and
 * jk_coriolis_matrix (24 nv + 16 nbody); with room to spare. The tests
 * check maxstack against it after every algorithm on random models. */
static size_t stack_size(const jk_model *m) {
  size_t nb = (size_t)m->nbody, nv = (size_t)m->nv, nq = (size_t)m->nq;
  return 2 * nq + 32 * nv + 64 * nb + 64;
}

double *jk_stack_alloc(jk_data *d, size_t n) {
  n = (n + 1) & ~(size_t)1; /* 16-byte alignment for the next one */
  if (d->pstack + n > d->nstack) {
    /* a bug of stack_size, never of the input: stop rather than corrupt */
    fprintf(stderr, "jk_stack_alloc: %zu + %zu doubles exceed the stack of %zu\n", d->pstack, n,
            d->nstack);
    abort();
  }
  double *p = d->stack + d->pstack;
  d->pstack += n;
  if (d->pstack > d->maxstack) d->maxstack = d->pstack;
  return p;
}

static void data_layout(jk_arena *a, jk_data *d, const jk_model *m) {
  size_t nb = (size_t)m->nbody, nv = (size_t)m->nv, dbl = sizeof(double);
  d->xrot = jk_carve(a, 9 * nb * dbl);
  d->xpos = jk_carve(a, 3 * nb * dbl);
  d->Xrot = jk_carve(a, 9 * nb * dbl);
  d->Xpos = jk_carve(a, 3 * nb * dbl);
  d->S = jk_carve(a, 6 * nv * dbl);
  d->v = jk_carve(a, 6 * nb * dbl);
  d->a = jk_carve(a, 6 * nb * dbl);
  d->f = jk_carve(a, 6 * nb * dbl);
  d->M = jk_carve(a, nv * nv * dbl);
  d->L = jk_carve(a, nv * nv * dbl);
  d->nstack = stack_size(m);
  d->stack = jk_carve(a, d->nstack * dbl);
}

jk_data *jk_data_create(const jk_model *m) {
  if (!m) return NULL;
  jk_data shape;
  jk_arena a = {NULL, 0};
  data_layout(&a, &shape, m);
  size_t head = (sizeof(jk_data) + 15) & ~(size_t)15;
  char *block = calloc(1, head + a.used);
  if (!block) return NULL;
  jk_data *d = (jk_data *)block;
  a.base = block + head;
  a.used = 0;
  data_layout(&a, d, m);
  jk_kinematics_constants(m, d);
  return d;
}

void jk_data_destroy(jk_data *d) { free(d); }
