//! A small Parquet writer and schema check shared by the dataset's tables: required
//! scalar columns and `LIST`s of required elements, one row group, uncompressed (any reader
//! opens it: pyarrow, pandas, DuckDB, Spark).

use crate::error::DataError;
use parquet::basic::Compression;
use parquet::data_type::{
    BoolType, ByteArray, ByteArrayType, DoubleType, FloatType, Int32Type, Int64Type,
};
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use std::path::Path;
use std::sync::Arc;

/// One column's values, in schema order.
#[derive(Clone, Debug)]
pub enum Column {
    Str(Vec<String>),
    I32(Vec<i32>),
    I64(Vec<i64>),
    F64(Vec<f64>),
    Bool(Vec<bool>),
    ListStr(Vec<Vec<String>>),
    ListF64(Vec<Vec<f64>>),
    ListF32(Vec<Vec<f32>>),
    ListI32(Vec<Vec<i32>>),
}

fn list_levels<T>(lists: &[Vec<T>]) -> (Vec<i16>, Vec<i16>) {
    let (mut def, mut rep) = (Vec::new(), Vec::new());
    for l in lists {
        if l.is_empty() {
            def.push(0);
            rep.push(0);
        }
        for i in 0..l.len() {
            def.push(1);
            rep.push(if i == 0 { 0 } else { 1 });
        }
    }
    (def, rep)
}

/// Writes `columns` under `schema` (a Parquet message type) to `path`.
pub fn write_table(path: &Path, schema: &str, columns: Vec<Column>) -> Result<(), DataError> {
    let err = |reason: String| DataError::Parquet {
        path: path.to_path_buf(),
        reason,
    };
    let schema = Arc::new(
        parquet::schema::parser::parse_message_type(schema)
            .expect("dataset schemas are constants that parse"),
    );
    let props = Arc::new(
        WriterProperties::builder()
            .set_compression(Compression::UNCOMPRESSED)
            .build(),
    );
    let file = std::fs::File::create(path).map_err(DataError::io(path))?;
    let mut writer =
        SerializedFileWriter::new(file, schema, props).map_err(|e| err(e.to_string()))?;
    let mut rg = writer.next_row_group().map_err(|e| err(e.to_string()))?;
    for c in columns {
        let mut col = rg
            .next_column()
            .map_err(|e| err(e.to_string()))?
            .ok_or_else(|| err("more columns than the schema has".into()))?;
        let r = match &c {
            Column::Str(v) => col.typed::<ByteArrayType>().write_batch(
                &v.iter()
                    .map(|s| ByteArray::from(s.as_str()))
                    .collect::<Vec<_>>(),
                None,
                None,
            ),
            Column::I32(v) => col.typed::<Int32Type>().write_batch(v, None, None),
            Column::I64(v) => col.typed::<Int64Type>().write_batch(v, None, None),
            Column::F64(v) => col.typed::<DoubleType>().write_batch(v, None, None),
            Column::Bool(v) => col.typed::<BoolType>().write_batch(v, None, None),
            Column::ListStr(v) => {
                let (d, p) = list_levels(v);
                let flat: Vec<ByteArray> = v
                    .iter()
                    .flatten()
                    .map(|s| ByteArray::from(s.as_str()))
                    .collect();
                col.typed::<ByteArrayType>()
                    .write_batch(&flat, Some(&d), Some(&p))
            }
            Column::ListF64(v) => {
                let (d, p) = list_levels(v);
                col.typed::<DoubleType>()
                    .write_batch(&v.concat(), Some(&d), Some(&p))
            }
            Column::ListF32(v) => {
                let (d, p) = list_levels(v);
                col.typed::<FloatType>()
                    .write_batch(&v.concat(), Some(&d), Some(&p))
            }
            Column::ListI32(v) => {
                let (d, p) = list_levels(v);
                col.typed::<Int32Type>()
                    .write_batch(&v.concat(), Some(&d), Some(&p))
            }
        };
        r.map_err(|e| err(e.to_string()))?;
        col.close().map_err(|e| err(e.to_string()))?;
    }
    rg.close().map_err(|e| err(e.to_string()))?;
    let file = writer.into_inner().map_err(|e| err(e.to_string()))?;
    file.sync_all().map_err(DataError::io(path))
}

/// Opens `path` and checks that its schema is `expected` (same message name and the same
/// column paths in order); errors name the file and the first difference.
pub fn open_checked(
    path: &Path,
    expected: &str,
) -> Result<SerializedFileReader<std::fs::File>, DataError> {
    let err = |reason: String| DataError::Parquet {
        path: path.to_path_buf(),
        reason,
    };
    let file = std::fs::File::open(path).map_err(DataError::io(path))?;
    let reader =
        SerializedFileReader::new(file).map_err(|e| err(format!("not a Parquet file: {e}")))?;
    let want = parquet::schema::parser::parse_message_type(expected)
        .expect("dataset schemas are constants that parse");
    let want = parquet::schema::types::SchemaDescriptor::new(Arc::new(want));
    let got = reader.metadata().file_metadata().schema_descr();
    if got.root_schema().name() != want.root_schema().name() {
        return Err(err(format!(
            "schema `{}`, expected `{}` (a foreign shard)",
            got.root_schema().name(),
            want.root_schema().name()
        )));
    }
    let names = |s: &parquet::schema::types::SchemaDescriptor| {
        s.columns()
            .iter()
            .map(|c| c.path().string())
            .collect::<Vec<_>>()
    };
    let (g, w) = (names(got), names(&want));
    if g != w {
        let i = g
            .iter()
            .zip(&w)
            .position(|(a, b)| a != b)
            .unwrap_or(g.len().min(w.len()));
        return Err(err(format!(
            "column {i} is {:?}, expected {:?} ({} columns, expected {})",
            g.get(i),
            w.get(i),
            g.len(),
            w.len()
        )));
    }
    Ok(reader)
}
