/* The MuJoCo error guard.
 *
 * MuJoCo reports fatal errors through mju_error, whose default handler prints
 * "Press Enter to exit" and calls exit(1). We install our own handlers once and run every
 * call that can fail under a thread-local setjmp: the error handler longjmps back to the
 * guarded call, which returns -1 with MuJoCo's message. Rust cannot call setjmp soundly,
 * which is why this lives in C. Only MuJoCo's C engine frames lie between setjmp and
 * longjmp (no Rust frames, no destructors), so the jump skips nothing that needs cleanup
 * beyond what mj_resetData restores on the Rust side.
 */
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <mujoco/mujoco.h>

#define CRRT_MSG_LEN 1024

static _Thread_local jmp_buf *crrt_jmp = NULL;
static _Thread_local char crrt_error[CRRT_MSG_LEN];
static _Thread_local char crrt_warning[CRRT_MSG_LEN];
static _Thread_local unsigned long crrt_nwarning = 0;

static void copy_msg(char *dst, const char *msg) {
  strncpy(dst, msg ? msg : "(no message)", CRRT_MSG_LEN - 1);
  dst[CRRT_MSG_LEN - 1] = '\0';
}

static void crrt_error_handler(const char *msg) {
  copy_msg(crrt_error, msg);
  if (crrt_jmp) {
    longjmp(*crrt_jmp, 1);
  }
  /* An error outside a guarded call: every fallible call is guarded, so this is a bug in
   * the safe layer. Never wait for Enter; fail loudly instead. */
  fprintf(stderr, "contact-rrt: unguarded MuJoCo error: %s\n", crrt_error);
  abort();
}

static void crrt_warning_handler(const char *msg) {
  /* Warnings are counted in mjData.warning; keep the text for error reports, print nothing. */
  copy_msg(crrt_warning, msg);
  crrt_nwarning++;
}

void crrt_install_handlers(void) {
  mju_user_error = crrt_error_handler;
  mju_user_warning = crrt_warning_handler;
}

const char *crrt_last_error(void) { return crrt_error; }
const char *crrt_last_warning(void) { return crrt_warning; }

/* Runs BODY under the guard; returns 0 on success, -1 if MuJoCo raised an error.
 * `volatile` keeps the saved outer pointer valid across the longjmp. */
#define GUARDED(BODY)                        \
  do {                                       \
    jmp_buf env;                             \
    jmp_buf *volatile outer = crrt_jmp;      \
    if (setjmp(env) != 0) {                  \
      crrt_jmp = outer;                      \
      return -1;                             \
    }                                        \
    crrt_jmp = &env;                         \
    BODY;                                    \
    crrt_jmp = outer;                        \
    return 0;                                \
  } while (0)

int crrt_make_data(const mjModel *m, mjData **out) {
  *out = NULL;
  GUARDED(*out = mj_makeData(m));
}

int crrt_copy_data(mjData *dest, const mjModel *m, const mjData *src) {
  GUARDED(mj_copyData(dest, m, src));
}

int crrt_step(const mjModel *m, mjData *d) { GUARDED(mj_step(m, d)); }

/* n steps under one guard; stops early (returning the count done in *done) when any of
 * the instability warnings fires, so a diverged rollout does not keep stepping. */
int crrt_step_n(const mjModel *m, mjData *d, int n, int *done) {
  *done = 0;
  GUARDED({
    for (int i = 0; i < n; i++) {
      mj_step(m, d);
      *done = i + 1;
      if (d->warning[mjWARN_BADQACC].number || d->warning[mjWARN_BADQPOS].number ||
          d->warning[mjWARN_BADQVEL].number) {
        break;
      }
    }
  });
}

int crrt_forward(const mjModel *m, mjData *d) { GUARDED(mj_forward(m, d)); }

int crrt_reset_data(const mjModel *m, mjData *d) { GUARDED(mj_resetData(m, d)); }

int crrt_jac_site(const mjModel *m, const mjData *d, mjtNum *jacp, mjtNum *jacr, int site) {
  GUARDED(mj_jacSite(m, d, jacp, jacr, site));
}

/* mj_loadXML reports parse and compile errors through its buffer, but can still reach
 * mju_error (allocation failures); guard it too. */
int crrt_load_xml(const char *path, mjModel **out, char *err, int err_len) {
  *out = NULL;
  GUARDED(*out = mj_loadXML(path, NULL, err, err_len));
}

/* Positions and com-based quantities for the current qpos, without dynamics: what
 * mj_jacSite needs. Used by the inverse kinematics. */
int crrt_kinematics(const mjModel *m, mjData *d) {
  GUARDED({
    mj_kinematics(m, d);
    mj_comPos(m, d);
  });
}
