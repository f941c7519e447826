//! Continuum tensors c, q, d, v of Eq. 7 (corrected, DERIVATION.md §5), numerically from the
//! discrete model: c_iajb = (4/V) Σ r_i r_j K_ab, q_aib = (4/V) Σ K̂_ab r_i, d = (4/V) Σ K̄,
//! v_ibjc = (4/V) Σ r_i r_j (K̿ − K̄)_bc.

use crate::packing::Discrete;
use continuumnize_spec as spec;
pub use spec::Tensor;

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

impl Tensors {
    /// The tensors of a discrete model.
    pub fn of(m: &Discrete) -> Self {
        let s = 4.0 / m.volume;
        let mut t = Tensors::default();
        for c in &m.contacts {
            let kv = c.k_bbar - c.k_bar;
            for i in 0..3 {
                for a in 0..3 {
                    for b in 0..3 {
                        t.q[a][i][b] += s * c.k_hat[(a, b)] * c.r[i];
                        for j in 0..3 {
                            t.c[i][a][j][b] += s * c.r[i] * c.r[j] * c.k[(a, b)];
                            t.v[i][a][j][b] += s * c.r[i] * c.r[j] * kv[(a, b)];
                        }
                    }
                }
            }
            for a in 0..3 {
                for b in 0..3 {
                    t.d[a][b] += s * c.k_bar[(a, b)];
                }
            }
        }
        t
    }

    /// The value of a component given as in `spec::Component` (1-based indices).
    pub fn get(&self, tensor: Tensor, idx: &[usize]) -> f64 {
        let i: Vec<usize> = idx.iter().map(|i| i - 1).collect();
        match tensor {
            Tensor::C => self.c[i[0]][i[1]][i[2]][i[3]],
            Tensor::Q => self.q[i[0]][i[1]][i[2]],
            Tensor::D => self.d[i[0]][i[1]],
            Tensor::V => self.v[i[0]][i[1]][i[2]][i[3]],
        }
    }
}

/// The structurally non-zero components of a description, valued from a discrete model.
pub fn numeric_components(desc: &spec::Packing, m: &Discrete) -> Vec<TensorValue> {
    let t = Tensors::of(m);
    spec::expand::tensors(desc)
        .into_iter()
        .map(|c| TensorValue {
            tensor: c.tensor,
            value: t.get(c.tensor, &c.indices),
            indices: c.indices,
        })
        .collect()
}
