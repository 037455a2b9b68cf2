// A strict little XML reader for the tests: parses a document into elements (name, attributes
// with entities decoded, text, children) and fails on anything not well-formed: unbalanced or
// mismatched tags, unquoted or repeated attributes, unknown entities, raw '<' or '&' in text.
#pragma once
#include <cctype>
#include <cstring>
#include <map>
#include <string>
#include <vector>

struct XmlElement {
    std::string name;
    std::map<std::string, std::string> attrs;
    std::string text;
    std::vector<XmlElement> children;
};

class XmlReader {
public:
    // false with *error set when the document is not well-formed
    bool parse(const std::string& doc, XmlElement* root, std::string* error) {
        s_ = doc;
        i_ = 0;
        if (s_.compare(0, 5, "<?xml") == 0) {
            const size_t end = s_.find("?>");
            if (end == std::string::npos) return fail("unterminated prolog", error);
            i_ = end + 2;
        }
        skip_space();
        if (!element(root, error)) return false;
        skip_space();
        if (i_ != s_.size()) return fail("content after the root element", error);
        return true;
    }

private:
    bool fail(const std::string& why, std::string* error) {
        *error = why + " at offset " + std::to_string(i_);
        return false;
    }
    void skip_space() {
        while (i_ < s_.size() && std::strchr(" \t\r\n", s_[i_])) ++i_;
    }
    static bool name_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':'; }
    std::string name() {
        const size_t start = i_;
        while (i_ < s_.size() && name_char(s_[i_])) ++i_;
        return s_.substr(start, i_ - start);
    }
    // decodes entities in raw text; false on a bare '&' or '<' or an unknown entity
    bool decode(const std::string& raw, std::string* out) {
        out->clear();
        for (size_t k = 0; k < raw.size(); ++k) {
            if (raw[k] == '<') return false;
            if (raw[k] != '&') {
                *out += raw[k];
                continue;
            }
            const size_t semi = raw.find(';', k);
            if (semi == std::string::npos) return false;
            const std::string ent = raw.substr(k + 1, semi - k - 1);
            static const std::map<std::string, char> known = {{"amp", '&'}, {"lt", '<'}, {"gt", '>'}, {"quot", '"'}, {"apos", '\''}};
            const auto it = known.find(ent);
            if (it == known.end()) return false;
            *out += it->second;
            k = semi;
        }
        return true;
    }
    bool element(XmlElement* e, std::string* error) {
        if (i_ >= s_.size() || s_[i_] != '<') return fail("expected '<'", error);
        ++i_;
        e->name = name();
        if (e->name.empty()) return fail("empty element name", error);
        for (;;) {
            skip_space();
            if (i_ >= s_.size()) return fail("unterminated start tag", error);
            if (s_.compare(i_, 2, "/>") == 0) {
                i_ += 2;
                return true;
            }
            if (s_[i_] == '>') {
                ++i_;
                break;
            }
            const std::string key = name();
            if (key.empty() || i_ + 1 >= s_.size() || s_[i_] != '=' || s_[i_ + 1] != '"')
                return fail("bad attribute in <" + e->name + ">", error);
            i_ += 2;
            const size_t end = s_.find('"', i_);
            if (end == std::string::npos) return fail("unterminated attribute value", error);
            std::string value;
            if (!decode(s_.substr(i_, end - i_), &value)) return fail("bad character or entity in attribute", error);
            if (e->attrs.count(key)) return fail("repeated attribute " + key, error);
            e->attrs[key] = value;
            i_ = end + 1;
        }
        // content: text and children up to the matching end tag
        for (;;) {
            const size_t lt = s_.find('<', i_);
            if (lt == std::string::npos) return fail("no end tag for <" + e->name + ">", error);
            std::string text;
            if (!decode(s_.substr(i_, lt - i_), &text)) return fail("bad character or entity in text", error);
            e->text += text;
            i_ = lt;
            if (s_.compare(i_, 2, "</") == 0) {
                i_ += 2;
                if (name() != e->name) return fail("mismatched end tag for <" + e->name + ">", error);
                skip_space();
                if (i_ >= s_.size() || s_[i_] != '>') return fail("bad end tag", error);
                ++i_;
                return true;
            }
            e->children.emplace_back();
            if (!element(&e->children.back(), error)) return false;
        }
    }

    std::string s_;
    size_t i_ = 0;
};

// every element named name below (and including) e, depth first
inline void find_elements(const XmlElement& e, const std::string& name, std::vector<const XmlElement*>* out) {
    if (e.name == name) out->push_back(&e);
    for (const XmlElement& c : e.children) find_elements(c, name, out);
}
