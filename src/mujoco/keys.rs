//! The model's keyframes (`<keyframe><key>`): read access, for checking exported plans.
use super::Model;

impl Model {
    /// Number of keyframes.
    pub fn nkey(&self) -> usize {
        // SAFETY: plain field read of a valid compiled model.
        unsafe { (*self.raw()).nkey.max(0) as usize }
    }

    /// Keyframe `k`'s time (s) and qpos (nq values), or `None` if out of range.
    pub fn key(&self, k: usize) -> Option<(f64, &[f64])> {
        if k >= self.nkey() {
            return None;
        }
        let nq = self.nq();
        // SAFETY: key_time holds nkey values and key_qpos nkey * nq (mjmodel.h), k < nkey;
        // the memory lives, unchanged, as long as the Model.
        unsafe {
            let m = &*self.raw();
            let qpos = std::slice::from_raw_parts(m.key_qpos.add(k * nq), nq);
            Some((*m.key_time.add(k), qpos))
        }
    }

    /// Keyframe `k`'s qvel (nv values), or `None` if out of range.
    pub fn key_qvel(&self, k: usize) -> Option<&[f64]> {
        if k >= self.nkey() {
            return None;
        }
        let nv = self.nv();
        // SAFETY: key_qvel holds nkey * nv values (mjmodel.h), k < nkey; the memory
        // lives, unchanged, as long as the Model.
        unsafe {
            let m = &*self.raw();
            Some(std::slice::from_raw_parts(m.key_qvel.add(k * nv), nv))
        }
    }
}
