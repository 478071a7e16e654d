// Lexer: token kinds, spellings, values and source ranges (line/column/end).
#include <gtest/gtest.h>

#include <cmath>

#include "lang/lexer.h"

using namespace strata::lang;

namespace {

struct Lexed {
    SourceFile file;
    std::vector<Token> tokens;  // without the final End
    std::vector<Comment> comments;
    Token end;
};

Lexed lex(const std::string& text) {
    Lexed l{SourceFile("t.vol", text), {}, {}, {}};
    Lexer lexer(l.file);
    while (true) {
        Token t = lexer.next();
        if (t.kind == TokenKind::End) {
            l.end = t;
            break;
        }
        l.tokens.push_back(t);
    }
    l.comments = lexer.take_comments();
    return l;
}

Token one(const std::string& text) {
    Lexed l = lex(text);
    EXPECT_EQ(l.tokens.size(), 1u) << text;
    return l.tokens.empty() ? Token{} : l.tokens[0];
}

}  // namespace

TEST(Lexer, KindsOfAnAssignment) {
    Lexed l = lex("STRIPED_CANDY = volume { thickness = 0.10 }");
    std::vector<TokenKind> kinds;
    std::vector<std::string> texts;
    for (const Token& t : l.tokens) {
        kinds.push_back(t.kind);
        texts.push_back(t.text);
    }
    EXPECT_EQ(kinds, (std::vector<TokenKind>{TokenKind::Name, TokenKind::Equals, TokenKind::Name, TokenKind::LBrace,
                                             TokenKind::Name, TokenKind::Equals, TokenKind::Float, TokenKind::RBrace}));
    EXPECT_EQ(texts, (std::vector<std::string>{"STRIPED_CANDY", "=", "volume", "{", "thickness", "=", "0.10", "}"}));
}

TEST(Lexer, RangesCountLinesAndColumnsFromOne) {
    Lexed l = lex("A = {\n  1.5 \"xy\"\n\tB }");
    ASSERT_EQ(l.tokens.size(), 7u);
    const Token& num = l.tokens[3];
    EXPECT_EQ(num.range.line(), 2);
    EXPECT_EQ(num.range.column(), 3);
    EXPECT_EQ(num.range.end_line(), 2);
    EXPECT_EQ(num.range.end_column(), 6);  // exclusive
    EXPECT_EQ(num.range.begin, 8u);
    EXPECT_EQ(num.range.end, 11u);
    const Token& str = l.tokens[4];
    EXPECT_EQ(str.range.column(), 7);
    EXPECT_EQ(str.range.end_column(), 11);  // the quotes are part of the token
    EXPECT_EQ(str.range.text(), "\"xy\"");
    const Token& b = l.tokens[5];
    EXPECT_EQ(b.range.line(), 3);
    EXPECT_EQ(b.range.column(), 2);  // a tab counts as one column
    EXPECT_EQ(l.end.range.begin, l.file.text().size());
}

TEST(Lexer, Integers) {
    for (auto [text, value] : std::vector<std::pair<std::string, long long>>{
             {"42", 42}, {"-3", -3}, {"+7", 7}, {"0", 0}, {"1100", 1100}, {"9223372036854775807", 9223372036854775807LL}}) {
        Token t = one(text);
        EXPECT_EQ(t.kind, TokenKind::Integer) << text;
        EXPECT_EQ(t.integer, value) << text;
        EXPECT_EQ(t.number, static_cast<double>(value)) << text;
        EXPECT_EQ(t.text, text);
    }
}

TEST(Lexer, Floats) {
    for (auto [text, value] : std::vector<std::pair<std::string, double>>{{"0.10", 0.10},
                                                                          {"-0.32", -0.32},
                                                                          {"1e-3", 0.001},
                                                                          {".5", 0.5},
                                                                          {"-.5", -0.5},
                                                                          {"5.", 5.0},
                                                                          {"2.5E+3", 2500.0},
                                                                          {"1e5", 100000.0},
                                                                          {"+1.0", 1.0}}) {
        Token t = one(text);
        EXPECT_EQ(t.kind, TokenKind::Float) << text;
        EXPECT_DOUBLE_EQ(t.number, value) << text;
        EXPECT_FALSE(t.error) << text;
    }
    Token tiny = one("1e-400");  // underflow is not an error
    EXPECT_EQ(tiny.kind, TokenKind::Float);
    EXPECT_GE(tiny.number, 0.0);
    EXPECT_LT(tiny.number, 1e-300);
}

TEST(Lexer, InvalidNumbersCarryAnError) {
    for (std::string text : {"1.2.3", "1e", "--3", "1e3.5", "1e+", "-", "1-2", "2E", "1e5e3"}) {
        Token t = one(text);
        EXPECT_EQ(t.kind, TokenKind::Invalid) << text;
        ASSERT_TRUE(t.error) << text;
        EXPECT_EQ(t.error->range.begin, 0u);
        EXPECT_EQ(t.error->range.end, text.size());
        EXPECT_NE(t.error->message.find("'" + text + "'"), std::string::npos) << t.error->message;
    }
    Token big = one("99999999999999999999");
    EXPECT_EQ(big.kind, TokenKind::Invalid);
    EXPECT_NE(big.error->message.find("too large"), std::string::npos);
    Token huge = one("1e999");
    EXPECT_EQ(huge.kind, TokenKind::Invalid);
}

TEST(Lexer, NamesIncludingDigitLedOnes) {
    for (std::string text : {"CHOCOLATE", "2D_EXTRUDE", "_x", "volume_1", "fill", "nothing", "3D", "e5"}) {
        Token t = one(text);
        EXPECT_EQ(t.kind, TokenKind::Name) << text;
        EXPECT_EQ(t.text, text);
    }
}

TEST(Lexer, Paths) {
    for (std::string text : {"candy.obj", "../data/x.ply", "/abs/x.off", "~/m.obj", "a-b.obj", "dir/file", "2d.obj",
                             "caf\xC3\xA9.obj"}) {
        Token t = one(text);
        EXPECT_EQ(t.kind, TokenKind::Path) << text;
        EXPECT_EQ(t.text, text);
    }
}

TEST(Lexer, WordThatIsNothingIsInvalid) {
    Token t = one("a-b");
    EXPECT_EQ(t.kind, TokenKind::Invalid);
    ASSERT_TRUE(t.error);
    EXPECT_NE(t.error->message.find("not a valid name, number or path"), std::string::npos);
}

TEST(Lexer, StringsAreUnescaped) {
    Token t = one(R"("a \"b\" \\ c\n\t\r")");
    EXPECT_EQ(t.kind, TokenKind::String);
    EXPECT_EQ(t.text, "a \"b\" \\ c\n\t\r");
    EXPECT_EQ(t.range.end, t.range.file->text().size());
    Token e = one("\"\"");
    EXPECT_EQ(e.kind, TokenKind::String);
    EXPECT_EQ(e.text, "");
    Token spaces = one("\"my file.obj\"");
    EXPECT_EQ(spaces.text, "my file.obj");
}

TEST(Lexer, UnknownEscapeAndUnterminatedString) {
    Token bad = one(R"("C:\data")");
    EXPECT_EQ(bad.kind, TokenKind::Invalid);
    ASSERT_TRUE(bad.error);
    EXPECT_EQ(bad.error->range.begin, 3u);  // at the backslash
    EXPECT_EQ(bad.error->range.end, 5u);
    Lexed l = lex("\"abc\nB");
    ASSERT_EQ(l.tokens.size(), 2u);
    EXPECT_EQ(l.tokens[0].kind, TokenKind::Invalid);
    EXPECT_EQ(l.tokens[0].error->range.begin, 0u);
    EXPECT_EQ(l.tokens[0].error->range.end, 4u);  // to the end of the line
    EXPECT_EQ(l.tokens[1].kind, TokenKind::Name);  // lexing goes on
}

TEST(Lexer, CommentsAreCollectedWithRanges) {
    Lexed l = lex("A = 1 /* kg/m^3 */\n// line\nB = candy.obj// note\n");
    ASSERT_EQ(l.comments.size(), 3u);
    EXPECT_EQ(l.comments[0].text, "/* kg/m^3 */");
    EXPECT_EQ(l.comments[0].range.line(), 1);
    EXPECT_EQ(l.comments[0].range.column(), 7);
    EXPECT_EQ(l.comments[1].text, "// line");
    EXPECT_EQ(l.comments[1].range.line(), 2);
    EXPECT_EQ(l.comments[2].text, "// note");
    ASSERT_EQ(l.tokens.size(), 6u);
    EXPECT_EQ(l.tokens[5].kind, TokenKind::Path);
    EXPECT_EQ(l.tokens[5].text, "candy.obj");  // the comment ends the word
}

TEST(Lexer, MultiLineCommentRange) {
    Lexed l = lex("A /* one\n  two */ B");
    ASSERT_EQ(l.comments.size(), 1u);
    const SourceRange& r = l.comments[0].range;
    EXPECT_EQ(r.line(), 1);
    EXPECT_EQ(r.column(), 3);
    EXPECT_EQ(r.end_line(), 2);
    EXPECT_EQ(r.end_column(), 9);
    ASSERT_EQ(l.tokens.size(), 2u);
    EXPECT_EQ(l.tokens[1].range.line(), 2);
    EXPECT_EQ(l.tokens[1].range.column(), 10);
}

TEST(Lexer, CommentsDoNotNestAndCrLfIsWhiteSpace) {
    Lexed l = lex("/* a /* b */ X\r\n// c\r\nY");
    ASSERT_EQ(l.tokens.size(), 2u);
    EXPECT_EQ(l.tokens[0].text, "X");
    EXPECT_EQ(l.tokens[1].text, "Y");
    ASSERT_EQ(l.comments.size(), 2u);
    EXPECT_EQ(l.comments[1].text, "// c");  // without the CR
}

TEST(Lexer, UnterminatedCommentIsReportedOnTheEndToken) {
    Lexed l = lex("A = 1\n  /* never closed\nB = 2");
    ASSERT_EQ(l.tokens.size(), 3u);
    ASSERT_TRUE(l.end.error);
    EXPECT_EQ(l.end.error->range.begin, 8u);
    EXPECT_EQ(l.end.error->range.end, 10u);
    EXPECT_EQ(l.end.error->range.line(), 2);
    EXPECT_EQ(l.end.error->range.column(), 3);
}

TEST(Lexer, PunctuationIsOneCharacter) {
    Lexed l = lex("Material* F(Vec3f &p)");
    std::vector<std::string> texts;
    for (const Token& t : l.tokens) texts.push_back(t.text);
    EXPECT_EQ(texts, (std::vector<std::string>{"Material", "*", "F", "(", "Vec3f", "&", "p", ")"}));
    EXPECT_EQ(l.tokens[1].kind, TokenKind::Punct);
}

TEST(Lexer, ResetRestartsAtAnOffset) {
    SourceFile f("t.vol", "A B C");
    Lexer lexer(f);
    EXPECT_EQ(lexer.next().text, "A");
    lexer.reset(4);
    Token c = lexer.next();
    EXPECT_EQ(c.text, "C");
    EXPECT_EQ(c.range.begin, 4u);
    EXPECT_EQ(lexer.next().kind, TokenKind::End);
}

TEST(Lexer, BinaryDetection) {
    EXPECT_FALSE(find_binary_byte("A = 1\n\t\r\f\v"));
    EXPECT_FALSE(find_binary_byte("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x8D\xAB"));  // 2, 3 and 4 byte UTF-8
    auto nul = find_binary_byte(std::string("ab\0c", 4));
    ASSERT_TRUE(nul);
    EXPECT_EQ(nul->offset, 2u);
    EXPECT_NE(nul->reason.find("NUL"), std::string::npos);
    auto bad = find_binary_byte("ok \xFF");
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->offset, 3u);
    EXPECT_NE(bad->reason.find("0xFF"), std::string::npos);
    EXPECT_TRUE(find_binary_byte("\xC0\x80"));          // overlong NUL
    EXPECT_TRUE(find_binary_byte("\xED\xA0\x80"));      // surrogate
    EXPECT_TRUE(find_binary_byte("\xF4\x90\x80\x80"));  // above U+10FFFF
    EXPECT_TRUE(find_binary_byte("\xE2\x82"));          // truncated
    EXPECT_TRUE(find_binary_byte("a\x01"));             // control character
}
