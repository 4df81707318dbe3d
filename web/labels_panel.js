// The label list: one row per label the server's label map holds (/api/info scan.labels), with
// its visibility, colour and opacity; changes go into state.labels.styles (kept in the URL) and
// re-render the slices and the 3D view.
const hex = (c) => '#' + c.map((x) => Math.round(x * 255).toString(16).padStart(2, '0')).join('');
const rgb = (h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16) / 255);

export function fillLabelPanel(section, scanLabels, state, onChange) {
  section.hidden = !scanLabels;
  if (!scanLabels) return;
  const list = section.querySelector('#label-list');
  const show = section.querySelector('#labels-show'), fill = section.querySelector('#labels-fill');
  show.checked = state.labels.show;
  fill.value = state.labels.fill;
  show.onchange = () => { state.labels.show = show.checked; onChange(); };
  fill.onchange = () => { state.labels.fill = Number(fill.value); onChange(); };
  list.replaceChildren(...scanLabels.labels.map((l) => {
    const style = () => state.labels.styles[l.label] ||
      { color: l.color, opacity: l.opacity, visible: l.visible };
    const row = document.createElement('div');
    row.className = 'row label-row';
    row.dataset.label = l.label;
    const visible = Object.assign(document.createElement('input'), { type: 'checkbox', checked: style().visible,
      title: 'show this label' });
    const color = Object.assign(document.createElement('input'), { type: 'color', value: hex(style().color) });
    const opacity = Object.assign(document.createElement('input'), { type: 'range', min: 0, max: 1, step: 0.05,
      value: style().opacity, title: 'opacity' });
    const name = Object.assign(document.createElement('span'), { textContent: `${l.label} ${l.name || ''}` });
    const update = () => {
      state.labels.styles[l.label] = { color: rgb(color.value), opacity: Number(opacity.value), visible: visible.checked };
      onChange();
    };
    for (const input of [visible, color, opacity]) input.addEventListener('change', update);
    row.append(visible, color, opacity, name);
    return row;
  }));
}
