//! Declarations of the C guard in `csrc/guard.c` (compiled by `build.rs`).
use mujoco_sys::{
    mjData, mjModel, mjrContext, mjrRect, mjtNum, mjvCamera, mjvOption, mjvPerturb, mjvScene,
};
use std::os::raw::{c_char, c_int};

extern "C" {
    pub fn crrt_install_handlers();
    pub fn crrt_last_error() -> *const c_char;
    pub fn crrt_make_data(m: *const mjModel, out: *mut *mut mjData) -> c_int;
    pub fn crrt_copy_data(dest: *mut mjData, m: *const mjModel, src: *const mjData) -> c_int;
    pub fn crrt_step(m: *const mjModel, d: *mut mjData) -> c_int;
    pub fn crrt_step_n(
        m: *const mjModel,
        d: *mut mjData,
        n: c_int,
        done: *mut c_int,
        t_last: *mut mjtNum,
    ) -> c_int;
    pub fn crrt_forward(m: *const mjModel, d: *mut mjData) -> c_int;
    pub fn crrt_reset_data(m: *const mjModel, d: *mut mjData) -> c_int;
    pub fn crrt_kinematics(m: *const mjModel, d: *mut mjData) -> c_int;
    pub fn crrt_inverse(m: *const mjModel, d: *mut mjData, same_pos: c_int) -> c_int;
    pub fn crrt_jac_site(
        m: *const mjModel,
        d: *const mjData,
        jacp: *mut mjtNum,
        jacr: *mut mjtNum,
        site: c_int,
    ) -> c_int;
    pub fn crrt_copy_model(src: *const mjModel, out: *mut *mut mjModel) -> c_int;
    pub fn crrt_set_const(m: *mut mjModel) -> c_int;
    pub fn crrt_load_xml(
        path: *const c_char,
        out: *mut *mut mjModel,
        err: *mut c_char,
        err_len: c_int,
    );
    pub fn crrt_camlight(m: *const mjModel, d: *mut mjData) -> c_int;
    pub fn crrt_mjv_make_scene(m: *const mjModel, scn: *mut mjvScene, maxgeom: c_int) -> c_int;
    pub fn crrt_mjr_make_context(
        m: *const mjModel,
        con: *mut mjrContext,
        fontscale: c_int,
    ) -> c_int;
    pub fn crrt_mjr_set_buffer(framebuffer: c_int, con: *mut mjrContext) -> c_int;
    pub fn crrt_mjv_update_scene(
        m: *const mjModel,
        d: *mut mjData,
        opt: *const mjvOption,
        pert: *const mjvPerturb,
        cam: *mut mjvCamera,
        catmask: c_int,
        scn: *mut mjvScene,
    ) -> c_int;
    pub fn crrt_mjr_render(viewport: mjrRect, scn: *mut mjvScene, con: *const mjrContext) -> c_int;
    pub fn crrt_mjr_read_pixels(rgb: *mut u8, viewport: mjrRect, con: *const mjrContext) -> c_int;
}
