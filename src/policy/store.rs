//! safetensors files with a JSON metadata header, written atomically (temp file + rename), read with
//! errors that name the file. Used by policy directories and training checkpoints.

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use candle_core::{Device, Tensor};

use crate::{Error, Result};

/// Writes `tensors` and `metadata` to `path` so that a reader sees either the old file or the whole
/// new one: the bytes go to `path.tmp`, are synced, then renamed over `path`.
pub fn write_atomic(
    path: &Path,
    tensors: &[(String, Tensor)],
    metadata: HashMap<String, String>,
) -> Result<()> {
    let bytes = safetensors::tensor::serialize(
        tensors.iter().map(|(k, t)| (k.as_str(), t)),
        Some(metadata),
    )
    .map_err(|e| Error::encode(path, "safetensors", e))?;
    write_bytes_atomic(path, &bytes)
}

/// The temp-file-and-rename write behind [`write_atomic`], for any bytes.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    let mut f = std::fs::File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
    f.write_all(bytes).map_err(|e| Error::io(&tmp, e))?;
    f.sync_all().map_err(|e| Error::io(&tmp, e))?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        // Make the rename itself durable; not every file system allows opening a directory, so best effort.
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

/// Reads a whole safetensors file, refusing a cut-off or malformed one with an error naming it.
pub fn read(
    path: &Path,
    dev: &Device,
) -> Result<(HashMap<String, Tensor>, HashMap<String, String>)> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let parsed = safetensors::SafeTensors::deserialize(&bytes).map_err(|e| Error::Parse {
        file: path.display().to_string(),
        msg: format!("not a complete safetensors file ({e})"),
    })?;
    let (_, meta) = safetensors::SafeTensors::read_metadata(&bytes).map_err(|e| Error::Parse {
        file: path.display().to_string(),
        msg: e.to_string(),
    })?;
    let metadata = meta.metadata().clone().unwrap_or_default();
    let mut tensors = HashMap::new();
    for (name, view) in parsed.tensors() {
        let t = Tensor::from_raw_buffer(
            view.data(),
            dtype_of(view.dtype(), path, &name)?,
            view.shape(),
            dev,
        )?;
        tensors.insert(name, t);
    }
    Ok((tensors, metadata))
}

fn dtype_of(d: safetensors::Dtype, path: &Path, name: &str) -> Result<candle_core::DType> {
    match d {
        safetensors::Dtype::F32 => Ok(candle_core::DType::F32),
        safetensors::Dtype::F64 => Ok(candle_core::DType::F64),
        safetensors::Dtype::U32 => Ok(candle_core::DType::U32),
        other => Err(Error::Invalid {
            file: path.display().to_string(),
            field: name.to_string(),
            msg: format!("unsupported dtype {other:?}"),
        }),
    }
}

/// Takes a named tensor out of a loaded file, with an error naming file and tensor when missing.
pub fn take(tensors: &mut HashMap<String, Tensor>, name: &str, path: &Path) -> Result<Tensor> {
    tensors.remove(name).ok_or_else(|| Error::Invalid {
        file: path.display().to_string(),
        field: name.to_string(),
        msg: "tensor missing".into(),
    })
}
