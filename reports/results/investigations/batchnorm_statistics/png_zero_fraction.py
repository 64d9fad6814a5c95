import zlib,struct,sys
def read_png_gray(path):
    data=open(path,'rb').read(); pos=8; idat=b''
    while pos<len(data):
        n=struct.unpack('>I',data[pos:pos+4])[0]; t=data[pos+4:pos+8]; c=data[pos+8:pos+8+n]
        if t==b'IHDR': w,h,bd,ct=struct.unpack('>IIBB',c[:10])
        if t==b'IDAT': idat+=c
        pos+=12+n
    raw=zlib.decompress(idat); ch={0:1,2:3,6:4,4:2}[ct]; stride=w*ch
    rows=[];prev=bytearray(stride);i=0
    for y in range(h):
        f=raw[i];line=bytearray(raw[i+1:i+1+stride]);i+=1+stride
        for x in range(stride):
            a=line[x-ch] if x>=ch else 0;b=prev[x];c=prev[x-ch] if x>=ch else 0
            if f==1: line[x]=(line[x]+a)&255
            elif f==2: line[x]=(line[x]+b)&255
            elif f==3: line[x]=(line[x]+((a+b)>>1))&255
            elif f==4:
                p=a+b-c;pa=abs(p-a);pb=abs(p-b);pc=abs(p-c)
                pr=a if pa<=pb and pa<=pc else (b if pb<=pc else c)
                line[x]=(line[x]+pr)&255
        rows.append(line[::ch]);prev=line
    return w,h,rows
for path in sys.argv[1:]:
    w,h,rows=read_png_gray(path); half=h//2
    bot=[v for r in rows[half+1:] for v in r]
    print(path.split('/')[-1] if '/' not in path[-40:] else path[-60:], 'reconstruction pixels exactly 0: %.3f'%(sum(1 for v in bot if v==0)/len(bot)))
