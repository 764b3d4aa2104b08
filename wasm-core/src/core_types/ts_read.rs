//! Reading ts-rs's declarations.

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Ty {
    /// An identifier or keyword type (`number`, `Vec3`, `null`).
    Name(String),
    /// A string literal, with its quotes.
    Str(String),
    Obj(Vec<Member>),
    Tuple(Vec<Ty>),
    Generic(String, Vec<Ty>),
    Union(Vec<Ty>),
    Inter(Vec<Ty>),
}

#[derive(Debug, Clone, PartialEq)]
pub(super) struct Member {
    pub(super) doc: Option<String>,
    pub(super) key: String,
    pub(super) optional: bool,
    pub(super) ty: Ty,
}

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Tok {
    Ident(String),
    Str(String),
    Doc(String),
    Punct(char),
}

pub(super) fn tokens(s: &str) -> Vec<Tok> {
    let b: Vec<char> = s.chars().collect();
    let mut out = vec![];
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_whitespace() {
            i += 1;
        } else if c == '/' && b.get(i + 1) == Some(&'*') {
            let end = (i + 2..b.len() - 1)
                .find(|&j| b[j] == '*' && b[j + 1] == '/')
                .expect("an unterminated comment in ts-rs output");
            let body: String = b[i + 2..end].iter().collect();
            let lines: Vec<String> = body
                .trim_start_matches('*')
                .lines()
                .map(|l| l.trim().trim_start_matches('*').trim().to_string())
                .filter(|l| !l.is_empty())
                .collect();
            out.push(Tok::Doc(lines.join("\n")));
            i = end + 2;
        } else if c == '"' {
            let mut j = i + 1;
            while b[j] != '"' {
                j += if b[j] == '\\' { 2 } else { 1 };
            }
            out.push(Tok::Str(b[i..=j].iter().collect()));
            i = j + 1;
        } else if c.is_alphanumeric() || c == '_' || c == '$' {
            let mut j = i;
            while j < b.len() && (b[j].is_alphanumeric() || b[j] == '_' || b[j] == '$') {
                j += 1;
            }
            out.push(Tok::Ident(b[i..j].iter().collect()));
            i = j;
        } else {
            out.push(Tok::Punct(c));
            i += 1;
        }
    }
    out
}

pub(super) struct Parser {
    pub(super) toks: Vec<Tok>,
    pub(super) at: usize,
}

impl Parser {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.at)
    }

    fn next(&mut self) -> Tok {
        let t = self.toks.get(self.at).cloned();
        self.at += 1;
        t.unwrap_or_else(|| panic!("ts-rs output ended early: {:?}", self.toks))
    }

    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(&Tok::Punct(c)) {
            self.at += 1;
            true
        } else {
            false
        }
    }

    fn expect(&mut self, c: char) {
        let t = self.next();
        assert_eq!(t, Tok::Punct(c), "in {:?}", self.toks);
    }

    fn ident(&mut self) -> String {
        match self.next() {
            Tok::Ident(s) => s,
            t => panic!("expected a name, found {t:?} in {:?}", self.toks),
        }
    }

    fn ty(&mut self) -> Ty {
        let mut parts = vec![self.inter()];
        while self.eat('|') {
            parts.push(self.inter());
        }
        if parts.len() == 1 {
            parts.pop().unwrap()
        } else {
            Ty::Union(parts)
        }
    }

    fn inter(&mut self) -> Ty {
        let mut parts = vec![self.primary()];
        while self.eat('&') {
            parts.push(self.primary());
        }
        if parts.len() == 1 {
            parts.pop().unwrap()
        } else {
            Ty::Inter(parts)
        }
    }

    fn list(&mut self, close: char) -> Vec<Ty> {
        let mut items = vec![];
        while !self.eat(close) {
            items.push(self.ty());
            if !self.eat(',') {
                self.expect(close);
                break;
            }
        }
        items
    }

    fn primary(&mut self) -> Ty {
        match self.next() {
            Tok::Punct('{') => Ty::Obj(self.members()),
            Tok::Punct('[') => Ty::Tuple(self.list(']')),
            Tok::Punct('(') => {
                let t = self.ty();
                self.expect(')');
                t
            }
            Tok::Str(s) => Ty::Str(s),
            Tok::Ident(name) => {
                if self.eat('<') {
                    Ty::Generic(name, self.list('>'))
                } else {
                    Ty::Name(name)
                }
            }
            t => panic!("unexpected {t:?} in {:?}", self.toks),
        }
    }

    fn members(&mut self) -> Vec<Member> {
        let mut out = vec![];
        loop {
            let doc = match self.peek() {
                Some(Tok::Doc(d)) => {
                    let d = d.clone();
                    self.at += 1;
                    Some(d)
                }
                _ => None,
            };
            if self.eat('}') {
                assert!(doc.is_none(), "a comment at the end of an object");
                return out;
            }
            let key = match self.next() {
                Tok::Ident(k) => k,
                Tok::Str(k) => {
                    let bare = k.trim_matches('"');
                    let ident = bare.chars().all(|c| c.is_alphanumeric() || c == '_')
                        && !bare.starts_with(|c: char| c.is_ascii_digit());
                    if ident {
                        bare.to_string()
                    } else {
                        k
                    }
                }
                t => panic!("expected a field name, found {t:?}"),
            };
            let optional = self.eat('?');
            self.expect(':');
            let ty = self.ty();
            out.push(Member {
                doc,
                key,
                optional,
                ty,
            });
            if !self.eat(',') && !self.eat(';') {
                self.expect('}');
                return out;
            }
        }
    }
}

/// `type Name = T;` → (Name, T).
pub(super) fn parse_decl(text: &str) -> (String, Ty) {
    let mut p = Parser {
        toks: tokens(text),
        at: 0,
    };
    assert_eq!(p.next(), Tok::Ident("type".into()), "{text}");
    let name = p.ident();
    p.expect('=');
    let ty = p.ty();
    p.expect(';');
    assert!(p.peek().is_none(), "trailing text in {text}");
    (name, ty)
}
