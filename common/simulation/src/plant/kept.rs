//! Which inputs a kept result belongs to: the plant reuses `H`, the bias, the articulated
//! inertias and the hybrid passes while their inputs are bit-identical (the stages of one
//! RK4 step and the end evaluation share many of them).

/// The inputs (one or more vectors, concatenated) a kept result was computed from, compared
/// bit for bit; invalid until [`Kept::set`]. Allocation-free after [`Kept::new`].
#[derive(Debug, Clone)]
pub(crate) struct Kept {
    inputs: Vec<f64>,
    valid: bool,
}

impl Kept {
    /// For inputs of `len` numbers in all.
    pub fn new(len: usize) -> Kept {
        Kept {
            inputs: vec![0.0; len],
            valid: false,
        }
    }

    /// The kept result belongs to exactly these inputs.
    pub fn holds(&self, parts: &[&[f64]]) -> bool {
        self.valid && {
            let mut kept = self.inputs.iter();
            parts
                .iter()
                .flat_map(|p| p.iter())
                .all(|x| kept.next().is_some_and(|k| k.to_bits() == x.to_bits()))
                && kept.next().is_none()
        }
    }

    /// The result is about to be recomputed (stays invalid if that fails).
    pub fn clear(&mut self) {
        self.valid = false;
    }

    /// The result now belongs to these inputs (`len` numbers in all).
    pub fn set(&mut self, parts: &[&[f64]]) {
        let mut at = 0;
        for p in parts {
            self.inputs[at..at + p.len()].copy_from_slice(p);
            at += p.len();
        }
        self.valid = at == self.inputs.len();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_kept_result_holds_only_for_its_own_inputs_bit_for_bit() {
        let mut k = Kept::new(3);
        assert!(!k.holds(&[&[1.0], &[2.0, 3.0]]), "nothing kept yet");
        k.set(&[&[1.0], &[2.0, 3.0]]);
        assert!(k.holds(&[&[1.0], &[2.0, 3.0]]));
        assert!(
            k.holds(&[&[1.0, 2.0, 3.0]]),
            "the same numbers, split otherwise"
        );
        assert!(!k.holds(&[&[1.0], &[2.0, 3.0 + f64::EPSILON * 4.0]]));
        assert!(!k.holds(&[&[1.0], &[2.0, 3.0], &[4.0]]), "longer");
        assert!(!k.holds(&[&[1.0], &[2.0]]), "shorter");
        k.set(&[&[0.0, 0.0, 0.0]]);
        assert!(
            !k.holds(&[&[-0.0, 0.0, 0.0]]),
            "-0 and 0 differ in their bits"
        );
        k.clear();
        assert!(!k.holds(&[&[0.0, 0.0, 0.0]]));
    }
}
