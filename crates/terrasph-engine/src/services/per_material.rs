//! The shared helper of the per-material registries that plugins fill in their `build` (the
//! stored energies of `energy`, the density ranges of `watchdog`): a `Vec<Option<T>>` indexed
//! by `MaterialId.0`, `None` for a material nobody registered.

use crate::ground::components::MaterialId;

/// Sets `by_material[material]` to `value`, growing the table with `None` as needed (a later
/// registration for the same material replaces the earlier one).
pub fn set_for_material<T: Clone>(by_material: &mut Vec<Option<T>>, material: MaterialId, value: T) {
    let m = material.0 as usize;
    if by_material.len() <= m {
        by_material.resize(m + 1, None);
    }
    by_material[m] = Some(value);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_for_material_grows_with_none_and_replaces() {
        let mut v: Vec<Option<u8>> = Vec::new();
        set_for_material(&mut v, MaterialId(2), 7);
        assert_eq!(v, [None, None, Some(7)]);
        set_for_material(&mut v, MaterialId(0), 1);
        set_for_material(&mut v, MaterialId(2), 9);
        assert_eq!(v, [Some(1), None, Some(9)]);
    }
}
