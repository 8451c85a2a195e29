//! JSON-RPC messages: what a frame's body is, and the replies and notifications the server
//! writes.
//!
//! A body is classified without trusting its shape: bad JSON is a parse error, JSON that is not
//! a request, notification or response is an invalid request, and both are answered (with the
//! request's id when it has a usable one, else `null`, as JSON-RPC 2.0 prescribes). Ids are kept
//! as the client sent them, so any JSON number or string is echoed back unchanged.

use serde_json::{Map, Value, json};

/// The error codes the server answers with (JSON-RPC 2.0 and the LSP).
pub mod code {
    pub const PARSE_ERROR: i64 = -32700;
    pub const INVALID_REQUEST: i64 = -32600;
    pub const METHOD_NOT_FOUND: i64 = -32601;
    pub const INVALID_PARAMS: i64 = -32602;
    pub const INTERNAL_ERROR: i64 = -32603;
    pub const SERVER_NOT_INITIALIZED: i64 = -32002;
    /// A request that is valid but cannot be carried out (a rename to a taken name).
    pub const REQUEST_FAILED: i64 = -32803;
}

/// One decoded body.
#[derive(Debug, PartialEq)]
pub enum Incoming {
    Request {
        id: Value,
        method: String,
        /// `null` when absent.
        params: Value,
    },
    Notification {
        method: String,
        params: Value,
    },
    /// A reply to something the server asked; the server asks nothing that needs one.
    Response,
    /// Unusable: answered with this error.
    Invalid {
        id: Value,
        code: i64,
        message: String,
    },
}

pub fn classify(body: &[u8]) -> Incoming {
    let value: Value = match serde_json::from_slice(body) {
        Ok(value) => value,
        Err(e) => {
            return Incoming::Invalid {
                id: Value::Null,
                code: code::PARSE_ERROR,
                message: format!("not JSON: {e}"),
            };
        }
    };
    let Value::Object(mut object) = value else {
        let what = match value {
            Value::Array(_) => "a batch (an array), which the protocol does not use",
            Value::Null => "`null`",
            _ => "not an object",
        };
        return invalid(Value::Null, format!("the message is {what}"));
    };
    let id = object.remove("id");
    // JSON-RPC ids are strings or numbers; anything else cannot be answered under it.
    let usable_id = id
        .clone()
        .filter(|id| id.is_string() || id.is_number())
        .unwrap_or(Value::Null);
    let params = match object.remove("params") {
        None | Some(Value::Null) => Value::Null,
        Some(params @ (Value::Object(_) | Value::Array(_))) => params,
        Some(_) => return invalid(usable_id, "`params` must be an object or an array".into()),
    };
    match object.remove("method") {
        Some(Value::String(method)) => match id {
            None => Incoming::Notification { method, params },
            Some(_) if usable_id.is_null() => {
                invalid(Value::Null, "the id must be a string or a number".into())
            }
            Some(_) => Incoming::Request {
                id: usable_id,
                method,
                params,
            },
        },
        Some(_) => invalid(usable_id, "`method` must be a string".into()),
        None if id.is_some() && (object.contains_key("result") || object.contains_key("error")) => {
            Incoming::Response
        }
        None => invalid(usable_id, "the message has no `method`".into()),
    }
}

fn invalid(id: Value, message: String) -> Incoming {
    Incoming::Invalid {
        id,
        code: code::INVALID_REQUEST,
        message,
    }
}

pub fn result(id: Value, result: Value) -> Value {
    json!({ "jsonrpc": "2.0", "id": id, "result": result })
}

pub fn error(id: Value, code: i64, message: impl Into<String>) -> Value {
    json!({ "jsonrpc": "2.0", "id": id, "error": { "code": code, "message": message.into() } })
}

pub fn notification(method: &str, params: Value) -> Value {
    let mut object = Map::new();
    object.insert("jsonrpc".into(), "2.0".into());
    object.insert("method".into(), method.into());
    object.insert("params".into(), params);
    Value::Object(object)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn code_of(body: &[u8]) -> Option<(Value, i64)> {
        match classify(body) {
            Incoming::Invalid { id, code, .. } => Some((id, code)),
            _ => None,
        }
    }

    #[test]
    fn malformed_bodies_are_answered_with_the_right_code() {
        let null = Value::Null;
        assert_eq!(code_of(b"{"), Some((null.clone(), code::PARSE_ERROR)));
        assert_eq!(code_of(b"\xff{}"), Some((null.clone(), code::PARSE_ERROR)));
        assert_eq!(code_of(b"[]"), Some((null.clone(), code::INVALID_REQUEST)));
        assert_eq!(
            code_of(b"null"),
            Some((null.clone(), code::INVALID_REQUEST))
        );
        assert_eq!(code_of(b"7"), Some((null.clone(), code::INVALID_REQUEST)));
        assert_eq!(
            code_of(br#"{"id":{},"method":"x"}"#),
            Some((null.clone(), code::INVALID_REQUEST))
        );
        assert_eq!(
            code_of(br#"{"id":3,"method":5}"#),
            Some((json!(3), code::INVALID_REQUEST))
        );
        assert_eq!(
            code_of(br#"{"id":"a","method":"x","params":1}"#),
            Some((json!("a"), code::INVALID_REQUEST))
        );
        assert_eq!(
            code_of(br#"{"id":4}"#),
            Some((json!(4), code::INVALID_REQUEST))
        );
    }

    #[test]
    fn ids_are_kept_as_sent() {
        let big = br#"{"jsonrpc":"2.0","id":12345678901234,"method":"m"}"#;
        assert_eq!(
            classify(big),
            Incoming::Request {
                id: json!(12345678901234_i64),
                method: "m".into(),
                params: Value::Null
            }
        );
        assert_eq!(
            classify(br#"{"method":"n","params":[1]}"#),
            Incoming::Notification {
                method: "n".into(),
                params: json!([1])
            }
        );
        assert_eq!(classify(br#"{"id":1,"result":null}"#), Incoming::Response);
    }
}
