-- Neovim as a real client of `kinema lsp` (run by tests/lsp_nvim.rs, after
-- editors/nvim.lua): opens tests/nvim/broken.kin, waits for the diagnostics and checks
-- their codes and ranges, asks hover on a joint and definition on a joint reference.
-- Any difference ends Neovim with exit code 1 and says what differed.

local failures = {}

local function check(what, got, want)
  if vim.inspect(got) ~= vim.inspect(want) then
    table.insert(failures, what .. ": got " .. vim.inspect(got) .. ", want " .. vim.inspect(want))
  end
end

local function finish()
  if #failures == 0 then
    io.stdout:write("nvim lsp test: ok\n")
    vim.cmd("qall!")
  else
    io.stdout:write("nvim lsp test failed:\n" .. table.concat(failures, "\n") .. "\n")
    vim.cmd("cquit 1")
  end
end

local function code_of(d)
  if d.code ~= nil then
    return d.code
  end
  local lsp = d.user_data and d.user_data.lsp
  return lsp and lsp.code
end

-- The one result of a request to the kinema client, or nil.
local function request(buf, method, params)
  local replies = vim.lsp.buf_request_sync(buf, method, params, 20000)
  for _, r in pairs(replies or {}) do
    if r.result ~= nil then
      return r.result
    end
  end
  return nil
end

local function position_params(buf, line, col)
  vim.api.nvim_win_set_cursor(0, { line + 1, col })
  local p = vim.lsp.util.make_position_params()
  p.textDocument = { uri = vim.uri_from_bufnr(buf) }
  return p
end

local ok, err = pcall(function()
  local path = os.getenv("KINEMA_NVIM_SCRIPT")
  vim.cmd("edit " .. vim.fn.fnameescape(path))
  local buf = vim.api.nvim_get_current_buf()
  check("filetype", vim.bo[buf].filetype, "kinema")

  local got_all = vim.wait(30000, function()
    return #vim.diagnostic.get(buf) >= 2
  end, 50)
  check("diagnostics arrived", got_all, true)
  local diags = vim.diagnostic.get(buf)
  table.sort(diags, function(a, b)
    return a.lnum < b.lnum
  end)
  local seen = {}
  for _, d in ipairs(diags) do
    -- Columns are bytes in Neovim: the `é` before `elbw` is two bytes, one UTF-16 unit.
    table.insert(seen, { code_of(d), d.lnum, d.col, d.end_lnum, d.end_col })
  end
  check("diagnostics", seen, {
    { "kinema::unknown_joint", 9, 11, 9, 15 },
    { "kinema::missing_unit", 11, 24, 11, 27 },
  })

  -- Hover on `elbow` in `pose q on arm { elbow = -30 }`.
  local hover = request(buf, "textDocument/hover", position_params(buf, 11, 17))
  local text = hover and hover.contents and hover.contents.value or ""
  local first = vim.split(text, "\n")[1]
  check("hover title", first, "**joint** `elbow` of skeleton `arm`")
  check("hover type", text:find("hinge(x), 1 DOF, `q[6]`", 1, true) ~= nil, true)
  check("hover chain", text:find("parent chain: elbow ← pelvis", 1, true) ~= nil, true)

  -- Definition of `hand` in `ik hand`: its declaration on line 4.
  local def = request(buf, "textDocument/definition", position_params(buf, 12, 21))
  local loc = def and (def.uri and def or def[1]) or {}
  check("definition uri", loc.uri, vim.uri_from_bufnr(buf))
  check("definition range", loc.range, {
    start = { line = 4, character = 15 },
    ["end"] = { line = 4, character = 19 },
  })
end)

if not ok then
  table.insert(failures, "error: " .. tostring(err))
end
finish()
