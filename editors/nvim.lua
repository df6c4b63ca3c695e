-- Kinema in Neovim (0.7 or later): `.kin` files get the `kinema` filetype and the
-- language server, `kinema lsp` (diagnostics, hover, go to definition, references,
-- rename, completion, formatting, quick fixes). Source it from your init.lua
-- (`dofile("/path/to/kinema/editors/nvim.lua")`) or copy it into your config.
-- `vim.g.kinema_cmd` names the binary when `kinema` is not on the PATH.
local group = vim.api.nvim_create_augroup("kinema", { clear = true })
local client_id = nil

vim.api.nvim_create_autocmd({ "BufRead", "BufNewFile" }, {
  group = group,
  pattern = "*.kin",
  callback = function(args)
    vim.bo[args.buf].filetype = "kinema"
    vim.bo[args.buf].commentstring = "// %s"
    if client_id == nil or vim.lsp.get_client_by_id(client_id) == nil then
      client_id = vim.lsp.start_client({
        name = "kinema",
        cmd = { vim.g.kinema_cmd or "kinema", "lsp" },
        root_dir = vim.fn.fnamemodify(args.file, ":p:h"),
      })
    end
    if client_id then
      vim.lsp.buf_attach_client(args.buf, client_id)
    end
  end,
})
