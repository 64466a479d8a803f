//! Host copies of a module's float parameters, keyed by their module path
//! (`dit.blocks.0.attn.q.weight`), and writing them back. Paths, unlike burn's random
//! `ParamId`s, are the same in every process that builds the same configuration, so they key
//! checkpoints and optimiser state.

use std::collections::BTreeMap;
use std::path::Path;

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param, ParamId};
use burn::prelude::*;
use burn::tensor::TensorData;

use crate::error::{Result, TrainError};

/// One parameter tensor on the host.
#[derive(Debug, Clone, PartialEq)]
pub struct HostTensor {
    /// Shape.
    pub shape: Vec<usize>,
    /// Row-major f32 values.
    pub values: Vec<f32>,
}

/// Path → (burn id, shape) of every float parameter, in visiting order.
pub fn param_ids<M: Module>(module: &M) -> BTreeMap<String, (ParamId, Vec<usize>)> {
    struct V {
        path: Vec<String>,
        out: BTreeMap<String, (ParamId, Vec<usize>)>,
    }
    impl ModuleVisitor for V {
        fn enter_module(&mut self, name: &str, _c: &str) {
            self.path.push(name.to_string());
        }
        fn exit_module(&mut self, _name: &str, _c: &str) {
            self.path.pop();
        }
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            let shape = param.val().dims().to_vec();
            self.out.insert(self.path.join("."), (param.id, shape));
        }
    }
    let mut v = V {
        path: Vec::new(),
        out: BTreeMap::new(),
    };
    module.visit(&mut v);
    v.out
}

fn to_host<const D: usize>(t: &Tensor<D>) -> HostTensor {
    HostTensor {
        shape: t.dims().to_vec(),
        values: t
            .clone()
            .into_data()
            .convert::<f32>()
            .try_into_vec::<f32>()
            .expect("float parameter to f32"),
    }
}

/// Host copies of every float parameter, by path.
pub fn snapshot<M: Module>(module: &M) -> BTreeMap<String, HostTensor> {
    struct V {
        path: Vec<String>,
        out: BTreeMap<String, HostTensor>,
    }
    impl ModuleVisitor for V {
        fn enter_module(&mut self, name: &str, _c: &str) {
            self.path.push(name.to_string());
        }
        fn exit_module(&mut self, _name: &str, _c: &str) {
            self.path.pop();
        }
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.out.insert(self.path.join("."), to_host(&param.val()));
        }
    }
    let mut v = V {
        path: Vec::new(),
        out: BTreeMap::new(),
    };
    module.visit(&mut v);
    v.out
}

/// Replaces the parameters named in `values` (same shapes; checked by the caller) and keeps
/// the others. Each replaced tensor keeps the `require_grad` flag of the one it replaces.
pub fn write_back<M: Module>(module: M, values: &BTreeMap<String, HostTensor>) -> M {
    struct W<'a> {
        path: Vec<String>,
        values: &'a BTreeMap<String, HostTensor>,
    }
    impl ModuleMapper for W<'_> {
        fn enter_module(&mut self, name: &str, _c: &str) {
            self.path.push(name.to_string());
        }
        fn exit_module(&mut self, _name: &str, _c: &str) {
            self.path.pop();
        }
        fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
            let key = self.path.join(".");
            let Some(h) = self.values.get(&key) else {
                return param;
            };
            let (id, tensor, mapper) = param.consume();
            assert_eq!(
                tensor.dims().to_vec(),
                h.shape,
                "write_back: shape of {key} changed (callers check shapes first)"
            );
            let grad = tensor.is_require_grad();
            let device = tensor.device();
            let mut fresh: Tensor<D> =
                Tensor::from_data(TensorData::new(h.values.clone(), h.shape.clone()), &device);
            if grad {
                fresh = fresh.require_grad();
            }
            Param::from_mapped_value(id, fresh, mapper)
        }
    }
    module.map(&mut W {
        path: Vec::new(),
        values,
    })
}

/// Writes tensors as an f32 safetensors file (atomically: `path.tmp`, then rename).
pub fn save_safetensors(
    path: &Path,
    tensors: &BTreeMap<String, HostTensor>,
    metadata: Option<std::collections::HashMap<String, String>>,
) -> Result<()> {
    let bytes: Vec<(String, Vec<u8>, Vec<usize>)> = tensors
        .iter()
        .map(|(k, t)| {
            (
                k.clone(),
                t.values.iter().flat_map(|v| v.to_le_bytes()).collect(),
                t.shape.clone(),
            )
        })
        .collect();
    let views: Vec<(String, safetensors::tensor::TensorView<'_>)> = bytes
        .iter()
        .map(|(k, b, s)| {
            (
                k.clone(),
                safetensors::tensor::TensorView::new(safetensors::Dtype::F32, s.clone(), b)
                    .expect("f32 view of matching length"),
            )
        })
        .collect();
    let tmp = path.with_extension("safetensors.tmp");
    safetensors::serialize_to_file(views, metadata, &tmp).map_err(|e| TrainError::Checkpoint {
        path: tmp.clone(),
        reason: e.to_string(),
    })?;
    std::fs::rename(&tmp, path).map_err(TrainError::io(path))
}

/// Reads every tensor of an f32 safetensors file.
pub fn load_safetensors(path: &Path) -> Result<BTreeMap<String, HostTensor>> {
    let bytes = std::fs::read(path).map_err(TrainError::io(path))?;
    let file =
        safetensors::SafeTensors::deserialize(&bytes).map_err(|e| TrainError::Checkpoint {
            path: path.to_path_buf(),
            reason: format!("not a safetensors file: {e}"),
        })?;
    let mut out = BTreeMap::new();
    for (name, view) in file.tensors() {
        if view.dtype() != safetensors::Dtype::F32 {
            return Err(TrainError::Checkpoint {
                path: path.to_path_buf(),
                reason: format!("tensor {name} is {:?}, expected F32", view.dtype()),
            });
        }
        let values = view
            .data()
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        out.insert(
            name,
            HostTensor {
                shape: view.shape().to_vec(),
                values,
            },
        );
    }
    Ok(out)
}

/// Loads weights into a freshly built module: every parameter must be in `tensors` with its
/// shape, and `tensors` must hold nothing else (else the file belongs to another
/// configuration).
pub fn load_into<M: Module>(
    module: M,
    tensors: &BTreeMap<String, HostTensor>,
    path: &Path,
) -> Result<M> {
    let expected = param_ids(&module);
    for (name, (_, shape)) in &expected {
        match tensors.get(name) {
            None => {
                return Err(TrainError::Checkpoint {
                    path: path.to_path_buf(),
                    reason: format!(
                        "no tensor {name} (shape {shape:?}): the checkpoint is from another model configuration"
                    ),
                });
            }
            Some(t) if &t.shape != shape => {
                return Err(TrainError::Checkpoint {
                    path: path.to_path_buf(),
                    reason: format!(
                        "tensor {name} has shape {:?}, this configuration expects {shape:?}: the checkpoint is from another model configuration",
                        t.shape
                    ),
                });
            }
            Some(_) => {}
        }
    }
    if let Some(extra) = tensors.keys().find(|k| !expected.contains_key(*k)) {
        return Err(TrainError::Checkpoint {
            path: path.to_path_buf(),
            reason: format!(
                "tensor {extra} is not a parameter of this configuration: the checkpoint is from another model configuration"
            ),
        });
    }
    Ok(write_back(module, tensors))
}
