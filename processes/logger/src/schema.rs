//! From a sample's column list to Arrow: the schema, and the typed buffers
//! that collect one segment's rows column by column.

use std::collections::HashMap;
use std::sync::Arc;

use arrow::array::{ArrayRef, BooleanArray, Float64Array, UInt32Array, UInt64Array};
use arrow::datatypes::{DataType, Field, Schema};
use savgs_ipc_types::{Column, ColumnType, Value};

use crate::DETERMINISTIC_KEY;

pub(crate) fn data_type(ty: ColumnType) -> DataType {
    match ty {
        ColumnType::F64 => DataType::Float64,
        ColumnType::U64 => DataType::UInt64,
        ColumnType::U32 => DataType::UInt32,
        ColumnType::Bool => DataType::Boolean,
    }
}

pub(crate) fn column_type(dt: &DataType) -> Option<ColumnType> {
    match dt {
        DataType::Float64 => Some(ColumnType::F64),
        DataType::UInt64 => Some(ColumnType::U64),
        DataType::UInt32 => Some(ColumnType::U32),
        DataType::Boolean => Some(ColumnType::Bool),
        _ => None,
    }
}

pub(crate) fn type_name(ty: ColumnType) -> &'static str {
    match ty {
        ColumnType::F64 => "f64",
        ColumnType::U64 => "u64",
        ColumnType::U32 => "u32",
        ColumnType::Bool => "bool",
    }
}

pub(crate) fn type_from_name(name: &str) -> Option<ColumnType> {
    match name {
        "f64" => Some(ColumnType::F64),
        "u64" => Some(ColumnType::U64),
        "u32" => Some(ColumnType::U32),
        "bool" => Some(ColumnType::Bool),
        _ => None,
    }
}

pub(crate) fn value_type(v: &Value) -> ColumnType {
    match v {
        Value::F64(_) => ColumnType::F64,
        Value::U64(_) => ColumnType::U64,
        Value::U32(_) => ColumnType::U32,
        Value::Bool(_) => ColumnType::Bool,
    }
}

/// Non-nullable fields; each carries whether it takes part in bit-for-bit
/// comparisons, so a log file describes itself without the sample types.
pub(crate) fn schema(columns: &[Column]) -> Arc<Schema> {
    let fields: Vec<Field> = columns
        .iter()
        .map(|c| {
            let meta = HashMap::from([(DETERMINISTIC_KEY.to_string(), c.deterministic.to_string())]);
            Field::new(c.name, data_type(c.ty), false).with_metadata(meta)
        })
        .collect();
    Arc::new(Schema::new(fields))
}

/// One column of the rows not yet handed to the Parquet encoder.
pub(crate) enum Buffer {
    F64(Vec<f64>),
    U64(Vec<u64>),
    U32(Vec<u32>),
    Bool(Vec<bool>),
}

impl Buffer {
    pub(crate) fn new(ty: ColumnType, capacity: usize) -> Buffer {
        match ty {
            ColumnType::F64 => Buffer::F64(Vec::with_capacity(capacity)),
            ColumnType::U64 => Buffer::U64(Vec::with_capacity(capacity)),
            ColumnType::U32 => Buffer::U32(Vec::with_capacity(capacity)),
            ColumnType::Bool => Buffer::Bool(Vec::with_capacity(capacity)),
        }
    }

    /// Appends `v`; the caller has checked that its type matches.
    pub(crate) fn push(&mut self, v: Value) {
        match (self, v) {
            (Buffer::F64(b), Value::F64(x)) => b.push(x),
            (Buffer::U64(b), Value::U64(x)) => b.push(x),
            (Buffer::U32(b), Value::U32(x)) => b.push(x),
            (Buffer::Bool(b), Value::Bool(x)) => b.push(x),
            // Unreachable after the type check of the whole row; ignoring it
            // here would desynchronise columns, so the check is the guard.
            _ => {}
        }
    }

    /// Moves the buffered values into an Arrow array, leaving the buffer
    /// empty with its capacity.
    pub(crate) fn take_array(&mut self) -> ArrayRef {
        match self {
            Buffer::F64(b) => {
                let cap = b.capacity();
                Arc::new(Float64Array::from(std::mem::replace(b, Vec::with_capacity(cap))))
            }
            Buffer::U64(b) => {
                let cap = b.capacity();
                Arc::new(UInt64Array::from(std::mem::replace(b, Vec::with_capacity(cap))))
            }
            Buffer::U32(b) => {
                let cap = b.capacity();
                Arc::new(UInt32Array::from(std::mem::replace(b, Vec::with_capacity(cap))))
            }
            Buffer::Bool(b) => Arc::new(BooleanArray::from(std::mem::take(b))),
        }
    }
}
