//! Typed values produced while lowering expressions: a shape (scalar, 3-vector, 3×3 matrix)
//! of symbolic SI expressions, with its physical dimension.

use crate::lower::ir::{Mat3, Vec3};
use crate::symbolic::expr::ExprId;
use crate::units::Dimension;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Scalar(ExprId),
    Vector(Vec3),
    Matrix(Mat3),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Typed {
    pub value: Value,
    pub dim: Dimension,
    /// A truth value (from a comparison or logic): only these may be `if` conditions.
    pub boolean: bool,
    /// A value of an enumeration (by index into the model's enum list): the variant's index.
    pub enumeration: Option<u32>,
}

impl Typed {
    pub fn scalar(id: ExprId, dim: Dimension) -> Typed {
        Typed {
            value: Value::Scalar(id),
            dim,
            boolean: false,
            enumeration: None,
        }
    }

    pub fn boolean(id: ExprId) -> Typed {
        Typed {
            value: Value::Scalar(id),
            dim: Dimension::DIMENSIONLESS,
            boolean: true,
            enumeration: None,
        }
    }

    pub fn vector(v: Vec3, dim: Dimension) -> Typed {
        Typed {
            value: Value::Vector(v),
            dim,
            boolean: false,
            enumeration: None,
        }
    }

    pub fn matrix(m: Mat3, dim: Dimension) -> Typed {
        Typed {
            value: Value::Matrix(m),
            dim,
            boolean: false,
            enumeration: None,
        }
    }

    /// A variant (index `variant`) of enumeration `enumeration`.
    pub fn variant(id: ExprId, enumeration: u32) -> Typed {
        Typed {
            value: Value::Scalar(id),
            dim: crate::units::Dimension::DIMENSIONLESS,
            boolean: false,
            enumeration: Some(enumeration),
        }
    }

    pub fn shape_name(&self) -> &'static str {
        if self.boolean {
            return "a truth value";
        }
        if self.enumeration.is_some() {
            return "an enum value";
        }
        match self.value {
            Value::Scalar(_) => "a scalar",
            Value::Vector(_) => "a vector",
            Value::Matrix(_) => "a matrix",
        }
    }

    pub fn as_scalar(&self) -> Option<ExprId> {
        match self.value {
            Value::Scalar(id) => Some(id),
            Value::Vector(_) | Value::Matrix(_) => None,
        }
    }

    pub fn as_vector(&self) -> Option<Vec3> {
        match self.value {
            Value::Vector(v) => Some(v),
            Value::Scalar(_) | Value::Matrix(_) => None,
        }
    }
}
