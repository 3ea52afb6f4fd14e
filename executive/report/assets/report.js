// report.html's script: the tick slider replays the run's status changes over the tree, and
// [data-tick] elements anywhere in the page (timeline bars, tick links) move the slider.
// The data is the JSON in <script id="run-data"> (report/page.py, page_data).
(function(){
const D=JSON.parse(document.getElementById('run-data').textContent);
const slider=document.getElementById('tick');

// A section's overlay checkbox shows or hides the overlays of every figure in that section.
document.querySelectorAll('input.overlay-toggle').forEach((box)=>{
  box.addEventListener('change',()=>{const section=box.closest('section');if(section)section.classList.toggle('hide-overlays',!box.checked);});});

const jump=(tick)=>{if(!slider)return;slider.value=String(tick);render();};
document.addEventListener('click',(ev)=>{const el=ev.target.closest('[data-tick]');if(el){ev.preventDefault();jump(+el.dataset.tick);if(el.tagName==='A')document.getElementById('tree').scrollIntoView({behavior:'smooth'});}});
if(!slider)return;
const box=document.querySelector('.svgbox');if(box)box.addEventListener('click',()=>box.classList.toggle('zoomed'));
const list=document.getElementById('treelist');
const rows=D.nodes.map((n)=>{
  const row=document.createElement('div');row.className='tn '+n.kind;row.style.paddingLeft=(n.depth*22)+'px';
  const box=document.createElement('span');box.className='box';box.textContent=n.name;
  const ty=document.createElement('span');ty.className='ty';ty.textContent=n.type;
  const fb=document.createElement('span');fb.className='fb';
  row.append(box,ty,fb);row.title=n.path;list.appendChild(row);return {row:row,box:box,fb:fb};});
// graphviz names node i of the tree event "n"+i (render.to_dot), which the SVG keeps as each node's <title>.
const shapes=new Array(D.nodes.length).fill(null);
document.querySelectorAll('#tree-svg g.node').forEach((g)=>{const t=g.querySelector('title');const m=t&&/^n(\d+)$/.exec(t.textContent.trim());if(m&&+m[1]<shapes.length)shapes[+m[1]]={g:g,title:t};});
const info=document.getElementById('tickinfo'),changesEl=document.getElementById('changes'),cursor=document.getElementById('cursor');
function render(){
  const tick=+slider.value;const st=new Array(D.nodes.length).fill(3),fb=new Array(D.nodes.length).fill('');const now=[];
  for(const c of D.changes){if(c[0]>tick)break;st[c[1]]=c[2];fb[c[1]]=D.strings[c[3]];if(c[0]===tick)now.push(c);}
  D.nodes.forEach((n,i)=>{const s=D.statuses[st[i]];const r=rows[i];r.box.className='box s-'+s;r.fb.textContent=fb[i];r.row.title=n.path+'  '+s+(fb[i]?'  '+fb[i]:'');
    const sh=shapes[i];if(sh){sh.g.setAttribute('class','node s-'+s);sh.title.textContent=n.path+'\n'+s+(fb[i]?'\n'+fb[i]:'');}});
  const t=D.times[Math.min(tick,D.times.length-1)]||0;
  info.textContent='tick '+tick+' / '+slider.max+'   t = '+t.toFixed(2)+' s';
  changesEl.textContent=now.length?('changed at this tick: '+now.map((c)=>D.nodes[c[1]].name+' → '+D.statuses[c[2]]).join(', ')):'no change at this tick';
  if(cursor){const x=D.tl.label+D.tl.width*Math.min(Math.max(t,0),D.end)/D.end;cursor.setAttribute('x1',x);cursor.setAttribute('x2',x);}
}
D.changes.sort((a,b)=>a[0]-b[0]);
slider.addEventListener('input',render);
let timer=null;const play=document.getElementById('play');
play.addEventListener('click',()=>{if(timer){clearInterval(timer);timer=null;play.textContent='▶';return;}
  if(+slider.value>=+slider.max)slider.value='0';play.textContent='❚❚';
  const step=Math.max(1,Math.round(+slider.max/300));
  timer=setInterval(()=>{const v=Math.min(+slider.value+step,+slider.max);slider.value=String(v);render();if(v>=+slider.max){clearInterval(timer);timer=null;play.textContent='▶';}},40);});
render();
})();
