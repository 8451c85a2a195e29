// The emtm extension: starts `emtm lsp` (the path is the `emtm.serverPath` setting) for
// `.emtm` files, and formats documents with `emtm fmt -`. Plain JavaScript, so the folder
// installs without a build step (after `npm install` for vscode-languageclient).
"use strict";

const { execFile } = require("child_process");
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function serverPath() {
  return vscode.workspace.getConfiguration("emtm").get("serverPath") || "emtm";
}

function activate(context) {
  const command = serverPath();
  const serverOptions = {
    run: { command, args: ["lsp"] },
    debug: { command, args: ["lsp"] },
  };
  const clientOptions = {
    documentSelector: [{ scheme: "file", language: "emtm" }, { scheme: "untitled", language: "emtm" }],
  };
  client = new LanguageClient("emtm", "emtm language server", serverOptions, clientOptions);
  client.start();

  // Formatting: the whole document through `emtm fmt -`; a file with syntax errors is left
  // as it is (the diagnostics already say why).
  context.subscriptions.push(
    vscode.languages.registerDocumentFormattingEditProvider("emtm", {
      provideDocumentFormattingEdits(document) {
        return new Promise((resolve) => {
          const child = execFile(serverPath(), ["fmt", "-"], (error, stdout) => {
            if (error) {
              resolve([]);
              return;
            }
            const whole = new vscode.Range(
              document.positionAt(0),
              document.positionAt(document.getText().length)
            );
            resolve([vscode.TextEdit.replace(whole, stdout)]);
          });
          child.stdin.end(document.getText());
        });
      },
    })
  );

  context.subscriptions.push(
    vscode.workspace.onDidChangeConfiguration((event) => {
      if (event.affectsConfiguration("emtm.serverPath")) {
        vscode.window.showInformationMessage("emtm: reload the window to use the new server path.");
      }
    })
  );
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
