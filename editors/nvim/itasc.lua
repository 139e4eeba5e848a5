-- Neovim (0.8+): put this in your config (e.g. ~/.config/nvim/after/plugin/itasc.lua).
-- Starts `itasc lsp` for Lua model/statechart files and .cpf property files, rooted at the
-- folder holding the model.
vim.filetype.add({ extension = { cpf = 'xml' } })
vim.api.nvim_create_autocmd('FileType', {
  pattern = { 'lua', 'xml' },
  callback = function(args)
    local file = vim.api.nvim_buf_get_name(args.buf)
    if vim.bo[args.buf].filetype == 'xml' and not file:match('%.cpf$') then return end
    vim.lsp.start({
      name = 'itasc',
      cmd = { 'itasc', 'lsp' },
      root_dir = vim.fs.dirname(file),
    })
  end,
})
