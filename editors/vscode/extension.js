// The Kinema extension's client: starts `kinema lsp` (the binary named by the
// `kinema.server.path` setting) for `.kin` files and talks to it over stdio.
"use strict";
const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration("kinema").get("server.path") || "kinema";
  const server = { command, args: ["lsp"], transport: TransportKind.stdio };
  client = new LanguageClient(
    "kinema",
    "Kinema language server",
    { run: server, debug: server },
    { documentSelector: [{ scheme: "file", language: "kinema" }, { scheme: "untitled", language: "kinema" }] }
  );
  context.subscriptions.push(client);
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
