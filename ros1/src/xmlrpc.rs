//! The subset of XML-RPC the ROS 1 master and nodes speak: calls and responses whose values
//! are integers, booleans, doubles, strings and arrays of them (a struct is read, and kept
//! as its members' values). A small reader of its own: the documents are machine-written
//! and a few hundred bytes long.

/// An XML-RPC value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Int(i32),
    Bool(bool),
    Double(f64),
    Str(String),
    Array(Vec<Value>),
}

impl Value {
    pub fn as_int(&self) -> Option<i32> {
        match self {
            Value::Int(i) => Some(*i),
            _ => None,
        }
    }
    pub fn as_str(&self) -> Option<&str> {
        match self {
            Value::Str(s) => Some(s),
            _ => None,
        }
    }
    pub fn as_array(&self) -> Option<&[Value]> {
        match self {
            Value::Array(a) => Some(a),
            _ => None,
        }
    }
}

impl From<&str> for Value {
    fn from(s: &str) -> Value {
        Value::Str(s.into())
    }
}

impl From<i32> for Value {
    fn from(i: i32) -> Value {
        Value::Int(i)
    }
}

/// A document that is not the XML-RPC expected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("XML-RPC: {0}")]
pub struct XmlRpcError(pub String);

fn escape(s: &str, out: &mut String) {
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            c => out.push(c),
        }
    }
}

fn write_value(v: &Value, out: &mut String) {
    out.push_str("<value>");
    match v {
        Value::Int(i) => out.push_str(&format!("<i4>{i}</i4>")),
        Value::Bool(b) => out.push_str(&format!("<boolean>{}</boolean>", *b as u8)),
        Value::Double(d) => out.push_str(&format!("<double>{d:?}</double>")),
        Value::Str(s) => {
            out.push_str("<string>");
            escape(s, out);
            out.push_str("</string>");
        }
        Value::Array(items) => {
            out.push_str("<array><data>");
            items.iter().for_each(|i| write_value(i, out));
            out.push_str("</data></array>");
        }
    }
    out.push_str("</value>");
}

/// A `methodCall` document.
pub fn call(method: &str, params: &[Value]) -> String {
    let mut out = String::from("<?xml version=\"1.0\"?><methodCall><methodName>");
    escape(method, &mut out);
    out.push_str("</methodName><params>");
    for p in params {
        out.push_str("<param>");
        write_value(p, &mut out);
        out.push_str("</param>");
    }
    out.push_str("</params></methodCall>");
    out
}

/// A `methodResponse` document with one value.
pub fn response(value: &Value) -> String {
    let mut out = String::from("<?xml version=\"1.0\"?><methodResponse><params><param>");
    write_value(value, &mut out);
    out.push_str("</param></params></methodResponse>");
    out
}

/// A piece of the document: an opening tag, a closing tag, or text between tags.
#[derive(Clone, Debug, PartialEq)]
enum Token {
    Open(String),
    Close(String),
    Text(String),
}

fn unescape(s: &str) -> Result<String, XmlRpcError> {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let end = rest[i..].find(';').ok_or_else(|| XmlRpcError(format!("an unterminated entity in {s:?}")))?;
        let entity = &rest[i + 1..i + end];
        let c = match entity {
            "lt" => '<',
            "gt" => '>',
            "amp" => '&',
            "quot" => '"',
            "apos" => '\'',
            e if e.starts_with("#x") => u32::from_str_radix(&e[2..], 16).ok().and_then(char::from_u32).unwrap_or('?'),
            e if e.starts_with('#') => e[1..].parse().ok().and_then(char::from_u32).unwrap_or('?'),
            e => return Err(XmlRpcError(format!("unknown entity &{e};"))),
        };
        out.push(c);
        rest = &rest[i + end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

fn tokens(doc: &str) -> Result<Vec<Token>, XmlRpcError> {
    let mut out = Vec::new();
    let mut rest = doc;
    while !rest.is_empty() {
        match rest.find('<') {
            Some(0) => {
                let end = rest.find('>').ok_or_else(|| XmlRpcError("an unterminated tag".into()))?;
                let tag = &rest[1..end];
                rest = &rest[end + 1..];
                if tag.starts_with('?') || tag.starts_with('!') {
                    continue;
                }
                if let Some(name) = tag.strip_prefix('/') {
                    out.push(Token::Close(name.trim().into()));
                } else if let Some(name) = tag.strip_suffix('/') {
                    let name = name.split_whitespace().next().unwrap_or("").to_string();
                    out.push(Token::Open(name.clone()));
                    out.push(Token::Close(name));
                } else {
                    out.push(Token::Open(tag.split_whitespace().next().unwrap_or("").into()));
                }
            }
            Some(i) => {
                out.push(Token::Text(unescape(&rest[..i])?));
                rest = &rest[i..];
            }
            None => {
                if !rest.trim().is_empty() {
                    return Err(XmlRpcError("text after the document".into()));
                }
                rest = "";
            }
        }
    }
    Ok(out)
}

/// Walks the tokens; whitespace between tags is skipped.
struct Parser {
    tokens: Vec<Token>,
    at: usize,
}

impl Parser {
    fn skip_space(&mut self) {
        while matches!(self.tokens.get(self.at), Some(Token::Text(t)) if t.trim().is_empty()) {
            self.at += 1;
        }
    }
    fn peek(&mut self) -> Option<&Token> {
        self.skip_space();
        self.tokens.get(self.at)
    }
    fn open(&mut self, name: &str) -> Result<(), XmlRpcError> {
        match self.peek() {
            Some(Token::Open(n)) if n == name => {
                self.at += 1;
                Ok(())
            }
            other => Err(XmlRpcError(format!("expected <{name}>, found {other:?}"))),
        }
    }
    fn close(&mut self, name: &str) -> Result<(), XmlRpcError> {
        match self.peek() {
            Some(Token::Close(n)) if n == name => {
                self.at += 1;
                Ok(())
            }
            other => Err(XmlRpcError(format!("expected </{name}>, found {other:?}"))),
        }
    }
    fn is_open(&mut self, name: &str) -> bool {
        matches!(self.peek(), Some(Token::Open(n)) if n == name)
    }
    /// The text up to the closing tag `name` (which is consumed), space kept.
    fn text_until(&mut self, name: &str) -> Result<String, XmlRpcError> {
        let text = match self.tokens.get(self.at) {
            Some(Token::Text(t)) => {
                self.at += 1;
                t.clone()
            }
            _ => String::new(),
        };
        match self.tokens.get(self.at) {
            Some(Token::Close(n)) if n == name => {
                self.at += 1;
                Ok(text)
            }
            other => Err(XmlRpcError(format!("expected </{name}>, found {other:?}"))),
        }
    }

    fn value(&mut self) -> Result<Value, XmlRpcError> {
        self.open("value")?;
        // A value without a type tag is a string.
        match (self.tokens.get(self.at), self.tokens.get(self.at + 1)) {
            (Some(Token::Close(n)), _) if n == "value" => {
                self.at += 1;
                return Ok(Value::Str(String::new()));
            }
            (Some(Token::Text(_)), Some(Token::Close(n))) if n == "value" => {
                return Ok(Value::Str(self.text_until("value")?));
            }
            _ => {}
        }
        let ty = match self.peek() {
            Some(Token::Open(t)) => t.clone(),
            other => return Err(XmlRpcError(format!("expected a value, found {other:?}"))),
        };
        self.at += 1;
        let bad = |text: &str| XmlRpcError(format!("<{ty}>{text}</{ty}> is not a {ty}"));
        let v = match ty.as_str() {
            "i4" | "int" => {
                let t = self.text_until(&ty)?;
                Value::Int(t.trim().parse().map_err(|_| bad(&t))?)
            }
            "boolean" => {
                let t = self.text_until(&ty)?;
                Value::Bool(match t.trim() {
                    "1" => true,
                    "0" => false,
                    _ => return Err(bad(&t)),
                })
            }
            "double" => {
                let t = self.text_until(&ty)?;
                Value::Double(t.trim().parse().map_err(|_| bad(&t))?)
            }
            "string" => Value::Str(self.text_until(&ty)?),
            "nil" => {
                self.close("nil")?;
                Value::Str(String::new())
            }
            "array" => {
                self.open("data")?;
                let mut items = Vec::new();
                while self.is_open("value") {
                    items.push(self.value()?);
                }
                self.close("data")?;
                self.close("array")?;
                Value::Array(items)
            }
            "struct" => {
                let mut items = Vec::new();
                while self.is_open("member") {
                    self.open("member")?;
                    self.open("name")?;
                    self.text_until("name")?;
                    items.push(self.value()?);
                    self.close("member")?;
                }
                self.close("struct")?;
                Value::Array(items)
            }
            other => return Err(XmlRpcError(format!("unsupported type <{other}>"))),
        };
        self.close("value")?;
        Ok(v)
    }

    fn params(&mut self) -> Result<Vec<Value>, XmlRpcError> {
        let mut out = Vec::new();
        if !self.is_open("params") {
            return Ok(out);
        }
        self.open("params")?;
        while self.is_open("param") {
            self.open("param")?;
            out.push(self.value()?);
            self.close("param")?;
        }
        self.close("params")?;
        Ok(out)
    }
}

/// Reads a `methodResponse`: its value, or the fault's as an error.
pub fn parse_response(doc: &str) -> Result<Value, XmlRpcError> {
    let mut p = Parser { tokens: tokens(doc)?, at: 0 };
    p.open("methodResponse")?;
    if p.is_open("fault") {
        p.open("fault")?;
        let fault = p.value()?;
        return Err(XmlRpcError(format!("fault: {fault:?}")));
    }
    let mut params = p.params()?;
    p.close("methodResponse")?;
    if params.len() != 1 {
        return Err(XmlRpcError(format!("a response with {} values", params.len())));
    }
    Ok(params.remove(0))
}

/// Reads a `methodCall`: the method's name and its parameters.
pub fn parse_call(doc: &str) -> Result<(String, Vec<Value>), XmlRpcError> {
    let mut p = Parser { tokens: tokens(doc)?, at: 0 };
    p.open("methodCall")?;
    p.open("methodName")?;
    let name = p.text_until("methodName")?.trim().to_string();
    let params = p.params()?;
    p.close("methodCall")?;
    Ok((name, params))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_call_round_trips_with_escaped_text() {
        let params = vec![
            Value::from("/phim <bridge> & co"),
            Value::Array(vec![Value::Array(vec!["TCPROS".into()])]),
            Value::Int(-3),
            Value::Bool(true),
            Value::Double(0.25),
        ];
        let (name, back) = parse_call(&call("requestTopic", &params)).unwrap();
        assert_eq!((name.as_str(), back), ("requestTopic", params));
    }

    /// What Python's xmlrpc (rosmaster's server) writes: newlines between tags, `<int>`,
    /// and a string without a type tag.
    #[test]
    fn reads_what_pythons_xmlrpc_writes() {
        let doc = "<?xml version='1.0'?>\n<methodResponse>\n<params>\n<param>\n<value><array><data>\n\
                   <value><int>1</int></value>\n<value><string>Registered [/x] as publisher of [/t]</string></value>\n\
                   <value><array><data>\n<value>http://127.0.0.1:4567/</value>\n</data></array></value>\n\
                   </data></array></value>\n</param>\n</params>\n</methodResponse>\n";
        let v = parse_response(doc).unwrap();
        let items = v.as_array().unwrap();
        assert_eq!(items[0].as_int(), Some(1));
        assert_eq!(items[1].as_str(), Some("Registered [/x] as publisher of [/t]"));
        assert_eq!(items[2].as_array().unwrap()[0].as_str(), Some("http://127.0.0.1:4567/"));
        assert_eq!(
            parse_response("<methodResponse><params><param><value></value></param></params></methodResponse>"),
            Ok(Value::Str(String::new()))
        );
    }

    #[test]
    fn a_fault_and_garbage_are_errors() {
        let fault = "<methodResponse><fault><value><struct><member><name>faultCode</name><value><int>1</int></value>\
                     </member></struct></value></fault></methodResponse>";
        assert!(parse_response(fault).unwrap_err().0.starts_with("fault"));
        for bad in [
            "",
            "<methodResponse>",
            "<html>no</html>",
            "<methodResponse><params><param><value><int>x</int></value></param></params></methodResponse>",
        ] {
            assert!(parse_response(bad).is_err(), "{bad:?}");
        }
    }
}
