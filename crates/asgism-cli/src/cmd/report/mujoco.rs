//! Section 9 of `asgism report`, "On a contact-physics plant (MuJoCo)": every
//! controller of the registry on the paper scene, once on the reduced model (28) and
//! once on the MuJoCo vehicle of the Python package (`python/asgism/mujoco.py`).
//!
//! The Rust report cannot run MuJoCo, so the section is the committed fragment
//! `docs/mujoco-table.md`, compiled in and embedded verbatim. It is written by
//!
//! ```sh
//! .venv/bin/python python/examples/cosim.py --all --markdown docs/mujoco-table.md
//! ```
//!
//! and checked against fresh runs by `python/tests/test_mujoco_doc.py` (its Rust-plant
//! columns on every run of the Python tests, one MuJoCo row in full, and the whole file
//! byte for byte with `ASGISM_MUJOCO_FULL=1`). The test below checks that the fragment
//! names every controller of the registry, so a new controller cannot be left out.
//!
//! Reference: E. Todorov, T. Erez, Y. Tassa, "MuJoCo: A physics engine for model-based
//! control", IROS 2012.

/// The committed fragment (`docs/mujoco-table.md`), written by `python/examples/cosim.py`.
pub const FRAGMENT: &str = include_str!("../../../../../docs/mujoco-table.md");

/// The section: its heading, then [`FRAGMENT`] verbatim.
pub fn section() -> String {
    format!("## 10. On a contact-physics plant (MuJoCo, from Python)\n\n{FRAGMENT}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fragment_has_both_plants_of_every_registered_controller() {
        for name in asgism_sim::controllers::names() {
            for plant in ["Rust (28)", "MuJoCo"] {
                let row = format!("| {name} | {plant} | ");
                assert!(
                    FRAGMENT.contains(&row),
                    "docs/mujoco-table.md has no row `{row}`: rerun \
                     `.venv/bin/python python/examples/cosim.py --all --markdown docs/mujoco-table.md`"
                );
            }
        }
        assert!(section().starts_with("## 10. "));
        assert!(FRAGMENT.ends_with('\n') && !FRAGMENT.ends_with("\n\n"));
    }
}
