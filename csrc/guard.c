/* The MuJoCo error guard.
 *
 * MuJoCo reports fatal errors through mju_error, whose default handler prints
 * "Press Enter to exit" and calls exit(1). We install our own handlers once (the global
 * mju_user_error / mju_user_warning) and run every engine call that can fail under a
 * thread-local setjmp: the error handler longjmps back to the guarded call, which returns
 * -1 with MuJoCo's message. Rust cannot call setjmp soundly, which is why this lives in C.
 *
 * What may lie between setjmp and longjmp: only MuJoCo 2.2.2's engine, which is C
 * (src/engine/ holds only .c files), so the jump skips no C++ destructor and no Rust frame;
 * what it leaves behind (a half-updated mjData, a marked stack) the Rust side clears with
 * mj_resetData.
 *
 * Loading is NOT guarded. mj_loadXML (src/xml/xml_api.cc) is C++ and holds
 * std::lock_guard<std::mutex> lock(themutex) for its whole body; a longjmp out of it would
 * skip that destructor (undefined behaviour; in practice the mutex stays locked and every
 * later load deadlocks). It needs no guard: mjCModel::Compile (src/user/user_model.cc)
 * installs its own thread-local error handler (_mjPRIVATE__set_tls_error_fn), which
 * mju_error (src/engine/engine_util_errmem.c) calls in preference to mju_user_error, and
 * turns engine errors into a message in the error buffer. Only the parser, before Compile,
 * can reach our handler, and only when mju_malloc fails (a <hfield nrow ncol> buffer or a
 * composite skin too large to allocate): that error cannot be recovered, so it aborts with
 * the message instead of jumping.
 */
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <mujoco/mujoco.h>

#define CRRT_MSG_LEN 1024

static _Thread_local jmp_buf *crrt_jmp = NULL;
static _Thread_local int crrt_loading = 0;
static _Thread_local char crrt_error[CRRT_MSG_LEN];

static void copy_msg(char *dst, const char *msg) {
  strncpy(dst, msg ? msg : "(no message)", CRRT_MSG_LEN - 1);
  dst[CRRT_MSG_LEN - 1] = '\0';
}

static void crrt_error_handler(const char *msg) {
  copy_msg(crrt_error, msg);
  if (crrt_jmp && !crrt_loading) {
    longjmp(*crrt_jmp, 1);
  }
  if (crrt_loading) {
    /* Inside mj_loadXML but outside its compiler's own handler: a jump would skip C++
     * destructors (and leave MuJoCo's loader mutex locked), returning would let MuJoCo
     * go on with a NULL buffer. Neither is survivable. */
    fprintf(stderr,
            "contact-rrt: unrecoverable MuJoCo error while parsing a scene: %s\n",
            crrt_error);
  } else {
    /* An error outside a guarded call: every fallible engine call is guarded, so this is
     * a bug in the safe layer (or Data::step_unguarded was misused). Never wait for
     * Enter; fail loudly instead. */
    fprintf(stderr, "contact-rrt: unguarded MuJoCo error: %s\n", crrt_error);
  }
  abort();
}

static void crrt_warning_handler(const char *msg) {
  /* MuJoCo counts warnings in mjData.warning (with the index in lastinfo), where the safe
   * layer reads them per Data and per call; its text is not needed (and mju_warningText
   * formats it in a process-wide static buffer). Print nothing, write no MUJOCO_LOG.TXT. */
  (void)msg;
}

void crrt_install_handlers(void) {
  mju_user_error = crrt_error_handler;
  mju_user_warning = crrt_warning_handler;
}

const char *crrt_last_error(void) { return crrt_error; }

/* The warnings that stop a step: all but mjWARN_VGEOMFULL (visualisation only). */
static int crrt_stop_warning(const mjData *d) {
  for (int i = 0; i < mjNWARNING; i++) {
    if (i != mjWARN_VGEOMFULL && d->warning[i].number) {
      return 1;
    }
  }
  return 0;
}

/* Each simulating call counts only its own warnings: the counters start from zero. */
static void clear_warnings(mjData *d) {
  for (int i = 0; i < mjNWARNING; i++) {
    d->warning[i].number = 0;
    d->warning[i].lastinfo = 0;
  }
}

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

int crrt_step(const mjModel *m, mjData *d) {
  clear_warnings(d);
  GUARDED(mj_step(m, d));
}

/* n steps under one guard; stops early (returning the count done in *done) at the first
 * step that raises a stopping warning (see crrt_stop_warning), so a diverged or degraded
 * rollout does not keep stepping. *t_last is the simulated time at the start of the last
 * step taken (MuJoCo resets the data, time included, when it finds a bad qpos/qvel/qacc). */
int crrt_step_n(const mjModel *m, mjData *d, int n, int *done, mjtNum *t_last) {
  *done = 0;
  *t_last = d->time;
  clear_warnings(d);
  GUARDED({
    for (int i = 0; i < n; i++) {
      *t_last = d->time;
      mj_step(m, d);
      *done = i + 1;
      if (crrt_stop_warning(d)) {
        break;
      }
    }
  });
}

int crrt_forward(const mjModel *m, mjData *d) {
  clear_warnings(d);
  GUARDED(mj_forward(m, d));
}

int crrt_reset_data(const mjModel *m, mjData *d) { GUARDED(mj_resetData(m, d)); }

int crrt_jac_site(const mjModel *m, const mjData *d, mjtNum *jacp, mjtNum *jacr, int site) {
  GUARDED(mj_jacSite(m, d, jacp, jacr, site));
}

/* mj_loadXML, unguarded (see the top of this file): parse and compile errors, including
 * engine errors raised while compiling, come back through `err`. */
void crrt_load_xml(const char *path, mjModel **out, char *err, int err_len) {
  crrt_loading = 1;
  *out = mj_loadXML(path, NULL, err, err_len);
  crrt_loading = 0;
}

/* Positions and com-based quantities for the current qpos, without dynamics: what
 * mj_jacSite needs. Used by the inverse kinematics. */
/* Inverse dynamics of the current qpos, qvel and qacc: qfrc_inverse. With same_pos, the
 * position stage (and the position sensors) of the previous call are reused
 * (mj_inverseSkip from mjSTAGE_POS): only valid if qpos has not changed since. Warnings
 * cleared first, as for the simulating calls. */
int crrt_inverse(const mjModel *m, mjData *d, int same_pos) {
  clear_warnings(d);
  GUARDED(mj_inverseSkip(m, d, same_pos ? mjSTAGE_POS : mjSTAGE_NONE, same_pos));
}

int crrt_kinematics(const mjModel *m, mjData *d) {
  GUARDED({
    mj_kinematics(m, d);
    mj_comPos(m, d);
  });
}

/* A deep copy of a model (mj_copyModel allocates with mju_malloc, which can raise). */
int crrt_copy_model(const mjModel *src, mjModel **out) {
  *out = NULL;
  GUARDED(*out = mj_copyModel(NULL, src));
}

/* Recomputes a model's derived constants (subtree masses, inverse weights, actuator
 * lengths at qpos0) after its fields were edited, with a scratch Data of its own that is
 * freed on every path. */
int crrt_set_const(mjModel *m) {
  mjData *volatile d = NULL;
  jmp_buf env;
  jmp_buf *volatile outer = crrt_jmp;
  if (setjmp(env) != 0) {
    crrt_jmp = outer;
    if (d) {
      mj_deleteData(d);
    }
    return -1;
  }
  crrt_jmp = &env;
  d = mj_makeData(m);
  mj_setConst(m, d);
  crrt_jmp = outer;
  mj_deleteData(d);
  return 0;
}

/* Rendering (src/mujoco/render.rs). mjr_* and mjv_* are C too (src/render/, src/engine/),
 * so the same guard applies; the caller makes its GL context current first. */
int crrt_mjv_make_scene(const mjModel *m, mjvScene *scn, int maxgeom) {
  GUARDED(mjv_makeScene(m, scn, maxgeom));
}

int crrt_mjr_make_context(const mjModel *m, mjrContext *con, int fontscale) {
  GUARDED(mjr_makeContext(m, con, fontscale));
}

int crrt_mjr_set_buffer(int framebuffer, mjrContext *con) {
  GUARDED(mjr_setBuffer(framebuffer, con));
}

int crrt_mjv_update_scene(const mjModel *m, mjData *d, const mjvOption *opt,
                          const mjvPerturb *pert, mjvCamera *cam, int catmask,
                          mjvScene *scn) {
  GUARDED(mjv_updateScene(m, d, opt, pert, cam, catmask, scn));
}

int crrt_mjr_render(mjrRect viewport, mjvScene *scn, const mjrContext *con) {
  GUARDED(mjr_render(viewport, scn, con));
}

int crrt_mjr_read_pixels(unsigned char *rgb, mjrRect viewport, const mjrContext *con) {
  GUARDED(mjr_readPixels(rgb, NULL, viewport, con));
}

/* Camera and light poses from the body poses (mj_kinematics and mj_comPos leave them
 * alone): what mjv_updateScene reads. mj_step recomputes them, so this changes no
 * simulation. */
int crrt_camlight(const mjModel *m, mjData *d) { GUARDED(mj_camlight(m, d)); }
