//! Continuum tensors c, q, d, v of Eq. 7 (corrected, DERIVATION.md §5), numerically from the
//! discrete model by the one definition of each component, `continuumnize_spec::expand::
//! tensor_term` (the same that gives the exact formulas).

use crate::discrete::{ContactBlocks, Discrete};
use continuumnize_spec as spec;
pub use spec::Tensor;
use spec::expand::tensor_term;
use spec::ir::BlockKind;

/// One tensor component's value.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TensorValue {
    /// Which tensor.
    #[serde(serialize_with = "tensor_name")]
    pub tensor: Tensor,
    /// 1-based indices in the tensor's index order.
    pub indices: Vec<usize>,
    /// Value: c, q, d in N/m², v in N.
    pub value: f64,
}

fn tensor_name<S: serde::Serializer>(t: &Tensor, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(t.name())
}

impl TensorValue {
    /// `c_1111` style label.
    pub fn label(&self) -> String {
        let idx: String = self.indices.iter().map(|i| i.to_string()).collect();
        format!("{}_{idx}", self.tensor.name())
    }
}

/// The full tensors in 3D index space (0-based).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tensors {
    /// c_iajb, N/m².
    pub c: [[[[f64; 3]; 3]; 3]; 3],
    /// q_aib, N/m².
    pub q: [[[f64; 3]; 3]; 3],
    /// d_ab, N/m².
    pub d: [[f64; 3]; 3],
    /// v_ibjc, N.
    pub v: [[[[f64; 3]; 3]; 3]; 3],
}

fn block(c: &ContactBlocks, kind: BlockKind, a: usize, b: usize) -> f64 {
    let m = match kind {
        BlockKind::K => &c.k,
        BlockKind::KHat => &c.k_hat,
        BlockKind::KBar => &c.k_bar,
        BlockKind::KBbar => &c.k_bbar,
    };
    m[(a, b)]
}

impl Tensors {
    /// The tensors of a discrete model.
    pub fn of(m: &Discrete) -> Self {
        let s = 4.0 / m.volume;
        let mut t = Tensors::default();
        for c in &m.contacts {
            let r = [c.r.x, c.r.y, c.r.z];
            let term = |tensor, idx: &[usize]| {
                tensor_term(tensor, idx, &s, &r, |kind, a, b| block(c, kind, a, b))
            };
            for i in 0..3 {
                for a in 0..3 {
                    for b in 0..3 {
                        t.q[a][i][b] += term(Tensor::Q, &[a, i, b]);
                        for j in 0..3 {
                            t.c[i][a][j][b] += term(Tensor::C, &[i, a, j, b]);
                            t.v[i][a][j][b] += term(Tensor::V, &[i, a, j, b]);
                        }
                    }
                }
            }
            for a in 0..3 {
                for b in 0..3 {
                    t.d[a][b] += term(Tensor::D, &[a, b]);
                }
            }
        }
        t
    }

    /// The value of a component given as in `spec::TensorFormula` (1-based indices).
    pub fn get(&self, tensor: Tensor, idx: &[usize]) -> f64 {
        let i: Vec<usize> = idx.iter().map(|i| i - 1).collect();
        match tensor {
            Tensor::C => self.c[i[0]][i[1]][i[2]][i[3]],
            Tensor::Q => self.q[i[0]][i[1]][i[2]],
            Tensor::D => self.d[i[0]][i[1]],
            Tensor::V => self.v[i[0]][i[1]][i[2]][i[3]],
        }
    }

    /// The values of the structurally non-zero components listed by a description's IR.
    pub fn components(&self, formulas: &[spec::TensorFormula]) -> Vec<TensorValue> {
        formulas
            .iter()
            .map(|c| TensorValue {
                tensor: c.tensor,
                value: self.get(c.tensor, &c.indices),
                indices: c.indices.clone(),
            })
            .collect()
    }
}
