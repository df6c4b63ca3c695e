// The VS Code extension's TextMate grammar (editors/vscode/syntaxes/kinema.tmLanguage.json)
// tokenized by vscode-textmate with the Oniguruma engine VS Code uses (both from
// .ci/node_modules, pinned by .ci/package-lock.json), over every shipped script:
// keywords, units, numbers, names and comments get their scopes. Run by
// tests/vscode_grammar.rs; exits non-zero with every difference listed.
import { createRequire } from "node:module";
import fs from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "../..");
const require = createRequire(path.join(root, ".ci/package.json"));
const vsctm = require("vscode-textmate");
const oniguruma = require("vscode-oniguruma");

const wasm = fs.readFileSync(require.resolve("vscode-oniguruma/release/onig.wasm"));
await oniguruma.loadWASM(wasm.buffer.slice(wasm.byteOffset, wasm.byteOffset + wasm.byteLength));
const registry = new vsctm.Registry({
  onigLib: Promise.resolve({
    createOnigScanner: (sources) => new oniguruma.OnigScanner(sources),
    createOnigString: (s) => new oniguruma.OnigString(s),
  }),
  loadGrammar: async (scopeName) => {
    if (scopeName !== "source.kinema") return null;
    const file = path.join(root, "editors/vscode/syntaxes/kinema.tmLanguage.json");
    return vsctm.parseRawGrammar(fs.readFileSync(file, "utf8"), file);
  },
});
const grammar = await registry.loadGrammar("source.kinema");

// The language's keywords: grammar/kinema.pest's `kw_*` rules.
const keywords = fs
  .readFileSync(path.join(root, "grammar/kinema.pest"), "utf8")
  .split("\n")
  .filter((l) => l.startsWith("kw_"))
  .map((l) => l.split('"')[1]);
const units = ["deg", "rad", "ms", "mm", "cm", "s", "f", "m"];

const failures = [];
const counts = { keyword: 0, unit: 0, number: 0, name: 0, comment: 0 };
const fail = (where, msg) => failures.push(`${where}: ${msg}`);
const has = (t, prefix) => t.scopes.some((s) => s.startsWith(prefix));

/// Tokens of `text`, each `{ text, scopes }`.
function tokenize(text) {
  let state = vsctm.INITIAL;
  const lines = [];
  for (const line of text.split(/\r?\n/)) {
    const r = grammar.tokenizeLine(line, state);
    lines.push(
      r.tokens.map((t) => ({ text: line.slice(t.startIndex, t.endIndex), scopes: t.scopes }))
    );
    state = r.ruleStack;
  }
  return lines;
}

function checkScript(name, text) {
  const lines = tokenize(text);
  lines.forEach((tokens, i) => {
    const where = `${name}:${i + 1}`;
    const lineText = tokens.map((t) => t.text).join("");
    if (/^\s*\/\//.test(lineText)) {
      for (const t of tokens.filter((t) => t.text.trim() !== "")) {
        if (!has(t, "comment.line")) fail(where, `\`${t.text}\` in a comment is ${t.scopes}`);
      }
      counts.comment++;
      return;
    }
    tokens.forEach((t, k) => {
      if (has(t, "comment") || has(t, "string")) {
        if (has(t, "comment")) counts.comment++;
        return;
      }
      const word = t.text.trim();
      if (word === "") return;
      if (keywords.includes(word)) {
        const ok = ["keyword", "storage.type", "support.function", "constant.language"].some((p) => has(t, p));
        if (!ok) fail(where, `keyword \`${word}\` is ${t.scopes}`);
        counts.keyword++;
      } else if (/^\d/.test(word)) {
        if (!has(t, "constant.numeric")) fail(where, `number \`${word}\` is ${t.scopes}`);
        counts.number++;
        const next = tokens[k + 1];
        if (next && units.includes(next.text)) {
          if (!has(next, "keyword.other.unit")) fail(where, `unit \`${next.text}\` is ${next.scopes}`);
          counts.unit++;
        }
      } else if (/^[A-Za-z_][A-Za-z0-9_]*$/.test(word) && !has(t, "keyword.other.unit")) {
        const ok = ["variable", "entity.name", "constant.language", "support.function"].some((p) => has(t, p));
        if (!ok) fail(where, `name \`${word}\` is ${t.scopes}`);
        counts.name++;
      }
    });
  });
}

const dir = path.join(root, "scripts");
const scripts = fs.readdirSync(dir).filter((f) => f.endsWith(".kin")).sort();
for (const f of scripts) checkScript(f, fs.readFileSync(path.join(dir, f), "utf8"));

// Exact scopes on one line of each kind.
const exact = (line, want) => {
  const got = tokenize(line)[0]
    .filter((t) => t.text.trim() !== "")
    .map((t) => [t.text.trim(), t.scopes[t.scopes.length - 1]]);
  if (JSON.stringify(got) !== JSON.stringify(want)) {
    fail(`exact \`${line}\``, `got ${JSON.stringify(got)}`);
  }
};
exact("joint elbow: hinge(x) limits(-150deg..0deg) // bends", [
  ["joint", "keyword.declaration.kinema"],
  ["elbow", "entity.name.tag.joint.kinema"],
  [":", "keyword.operator.kinema"],
  ["hinge", "storage.type.joint.kinema"],
  ["(", "source.kinema"],
  ["x", "variable.other.kinema"],
  [")", "source.kinema"],
  ["limits", "keyword.other.kinema"],
  ["(", "source.kinema"],
  ["-", "keyword.operator.kinema"],
  ["150", "constant.numeric.kinema"],
  ["deg", "keyword.other.unit.kinema"],
  ["..", "keyword.operator.kinema"],
  ["0", "constant.numeric.kinema"],
  ["deg", "keyword.other.unit.kinema"],
  [")", "source.kinema"],
  ["// bends", "comment.line.double-slash.kinema"],
]);
exact('skeleton bugs = generate "centipede.rhai" (legs: 12)', [
  ["skeleton", "keyword.declaration.kinema"],
  ["bugs", "entity.name.type.skeleton.kinema"],
  ["=", "keyword.operator.kinema"],
  ["generate", "keyword.control.import.kinema"],
  ['"', "string.quoted.double.kinema"],
  ["centipede.rhai", "string.quoted.double.kinema"],
  ['"', "string.quoted.double.kinema"],
  ["(", "source.kinema"],
  ["legs", "variable.other.kinema"],
  [":", "keyword.operator.kinema"],
  ["12", "constant.numeric.kinema"],
  [")", "source.kinema"],
]);

for (const [what, n] of Object.entries(counts)) {
  if (n === 0) fail("scripts", `no ${what} was checked`);
}
if (failures.length > 0) {
  console.log(failures.join("\n"));
  process.exit(1);
}
console.log(`grammar ok: ${scripts.length} scripts, ${JSON.stringify(counts)}`);
