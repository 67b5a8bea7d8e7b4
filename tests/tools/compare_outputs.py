#!/usr/bin/env python3
"""Compares two folders written by bundled_outputs.sh: every JSON value and CSV cell must be equal,
except timings, memory, dates (and checksums over them), cache paths and the output folder's own
path.
Usage: tests/tools/compare_outputs.py BEFORE AFTER  (exit 1 if any file differs)."""
import json,sys,os,re
# (a table's checksum covers its phases' wall times and dates)
skip=re.compile(r'time|timing|seconds|peak_memory|wall|date|created|elapsed|_s$|cache|checksum', re.I)
def norm(d):
    if isinstance(d,dict): return {k:norm(v) for k,v in d.items() if not skip.search(k)}
    if isinstance(d,list): return [norm(x) for x in d]
    return d
a,b=os.path.realpath(sys.argv[1]),os.path.realpath(sys.argv[2]); bad=0; n=0
for root,_,files in os.walk(a):
    for f in files:
        p=os.path.join(root,f); q=os.path.join(b,os.path.relpath(p,a))
        if not os.path.exists(q): print('missing',q); bad+=1; continue
        if f.endswith('.json'):
            try: x=norm(json.loads(open(p).read().replace(a,'OUT'))); y=norm(json.loads(open(q).read().replace(b,'OUT')))
            except Exception as e: print('unreadable',p,e); bad+=1; continue
            n+=1
            if x!=y:
                bad+=1; print('DIFF',p)
                def diff(x,y,path=''):
                    if type(x)!=type(y): print('  ',path,str(x)[:80],str(y)[:80]); return
                    if isinstance(x,dict):
                        for k in set(x)|set(y): diff(x.get(k),y.get(k),path+'/'+k)
                    elif isinstance(x,list):
                        if len(x)!=len(y): print('  ',path,'len',len(x),len(y)); return
                        for i,(u,v) in enumerate(zip(x,y)): diff(u,v,path+f'[{i}]')
                    elif x!=y: print('  ',path,str(x)[:80],str(y)[:80])
                diff(x,y)
        elif f.endswith('.csv'):
            n+=1
            
            la=open(p).read().splitlines(); lb=open(q).read().splitlines()
            hdr=la[0].split(',') if la else []
            keep=[i for i,h in enumerate(hdr) if not skip.search(h)]
            fa=[[r.split(',')[i] for i in keep if i < len(r.split(','))] for r in la[1:]]
            fb=[[r.split(',')[i] for i in keep if i < len(r.split(','))] for r in lb[1:]]
            if fa!=fb or la[:1]!=lb[:1]: bad+=1; print('DIFF csv',p)
print(f'{n} files compared, {bad} differ')
sys.exit(1 if bad else 0)
